"""League interop (DESIGN.md §7a): the SSL vision, referee, log and simulator protocols.

Pure parts (decode, merge, referee, log format, encoders) take bytes and values and return
values; the only sockets are in ``net.py``. The ``.proto`` files in ``proto/`` are compiled by
the build (``make protos``); the generated modules are not in git.
"""
