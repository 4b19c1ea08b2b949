import sys

from ailc.cli import main

sys.exit(main())
