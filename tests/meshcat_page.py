"""The Meshcat commands a replay page (Meshcat.StaticHtml) inlines: base64 msgpack, one per command."""

import base64
import re

import msgpack  # Meshcat's messages are msgpack (a dependency of the test extra's `distributed`)


def page_messages(page: str) -> list[dict]:
    """Every Meshcat command inlined in the page, in order."""
    decoded = []
    for blob in re.findall(r"base64,([A-Za-z0-9+/=]+)", page):
        try:
            message = msgpack.unpackb(base64.b64decode(blob))
        except Exception:  # the page's other inlined data (scripts, images)
            continue
        if isinstance(message, dict) and "type" in message:
            decoded.append(message)
    return decoded
