"""``python -m lbcl_mj``: the same as the ``lbcl-mj`` command."""

import sys

from lbcl_mj.cli import main

sys.exit(main())
