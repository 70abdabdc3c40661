"""``python -m lbcl_mj``: the same as the ``lbcl-mj`` command."""

from lbcl_mj.cli import command

command()
