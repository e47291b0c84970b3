import sys

from bench.cli import main, skip_mf4_support

skip_mf4_support(sys.argv[1:])  # a node process or a scenario-running command: no MF4, less start-up
sys.exit(main())
