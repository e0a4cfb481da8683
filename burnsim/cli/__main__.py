"""``python -m burnsim.cli``: the same as the ``burnsim`` command."""

from burnsim.cli import main

main()
