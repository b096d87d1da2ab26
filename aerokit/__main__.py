from aerokit.cli import main

main()
