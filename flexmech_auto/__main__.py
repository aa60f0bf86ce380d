"""`python -m flexmech_auto` is the `flexmech` command."""
from .cli import main

raise SystemExit(main())
