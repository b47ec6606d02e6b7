"""``python -m osmag_wifi_spec``: the same as ``osmag-tool``."""

from osmag_wifi_spec.tools.main import app

app(prog_name="osmag-tool")
