import sys

try:
    from ailc.cli import main
except KeyboardInterrupt:  # (before ailc.cli takes signals itself: nothing was done yet)
    sys.stderr.write("interrupted while starting; nothing was done\n")
    sys.exit(130)

sys.exit(main())
