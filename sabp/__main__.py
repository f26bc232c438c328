import sys

from sabp.cli import main

sys.exit(main())
