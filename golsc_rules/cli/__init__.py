"""The golsc-rules command line: thin typer commands, the only layer that prints."""
