"""The command line's commands, one module per area (``python -m pipeline COMMAND -h``).

Each module defines ``register_cli(subparsers)``, adding its sub-commands with
``set_defaults(func=...)``; a command function takes the parsed arguments and returns an exit
code. Commands raise `pipeline.errors.UserError` / `ProblemsError`; `pipeline.cli.main`
turns them into messages and exit codes. The domain modules they call carry no argparse.

- `morphology`  ``validate``, ``derive``
- `simulate`    ``simulate``, ``walking-test`` and the simulation-settings flags they share
- `analyse`     ``analyse``
- `report`      ``report species``, ``report compare``
- `human_speeds` ``human-speeds`` (the human's gaits at prescribed speeds against issue 22)
- `ship`        ``ship`` (a candidate gait becomes a shipped `genomes/best.json`)

The search commands (``evolve``, ``screen``, ``merge-screen``) are `pipeline.optimise.cli`.
"""
