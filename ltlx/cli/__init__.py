"""The `ltlx` command line (typer). The only layer that prints, draws to files and exits."""
