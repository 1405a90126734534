"""``python -m maapf_mj …`` is the ``maapf`` command."""

import sys

from maapf_mj.cli import main

sys.exit(main())
