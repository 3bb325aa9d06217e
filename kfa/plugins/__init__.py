"""In-tree plugins, one per file: ``kfa/plugins/<kind>/<name>.py``. The registry imports them all."""
