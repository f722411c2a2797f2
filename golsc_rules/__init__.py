"""golsc-rules: write, check and use a corpus of formal traffic rules."""

__version__ = "0.1.0"
