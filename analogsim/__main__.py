"""``python -m analogsim``: the ``analogsim`` command."""
import sys

from .cli import main

sys.exit(main())
