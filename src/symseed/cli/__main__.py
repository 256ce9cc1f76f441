import sys

from symseed.cli import main

sys.exit(main())
