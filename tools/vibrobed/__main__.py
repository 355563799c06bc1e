"""python3 -m vibrobed report|plot ...: the console scripts without installing."""

import sys

from .cli import main

sys.exit(main())
