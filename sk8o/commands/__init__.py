"""One module per `sk8o` subcommand; each defines register(subparsers)."""
