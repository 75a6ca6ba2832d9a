import sys

from fastbowl.cli import main

sys.exit(main())
