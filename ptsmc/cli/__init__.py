"""The command line: ``python -m ptsmc ...``, one module per command."""
