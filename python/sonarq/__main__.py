"""``python -m sonarq train|eval|convert [OPTIONS]``: the command line (see ``sonarq.cli``)."""

from sonarq.cli import main

main()
