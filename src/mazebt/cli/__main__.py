import sys

from mazebt.cli import main

sys.exit(main())
