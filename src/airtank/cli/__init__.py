"""Command-line interface (typer).  Each topic lives in ``cli/_<topic>.py`` with ``register(app)``."""
