import sys

from beetdem.cli import main

sys.exit(main())
