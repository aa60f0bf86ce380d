"""`python -m flexmech_auto` is the `flexmech` command."""
from .cli import command

raise SystemExit(command())
