"""Run the command line as ``python -m golsc_rules``."""

from golsc_rules.cli.main import run

if __name__ == "__main__":
    run()
