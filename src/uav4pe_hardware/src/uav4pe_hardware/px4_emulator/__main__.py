"""`python -m uav4pe_hardware.px4_emulator`: the command-line tool."""
import sys

from .cli import main

sys.exit(main())
