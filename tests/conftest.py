"""Test-session settings: the command line's on-disk point cache goes to a directory of this session (the tests
neither read a user's cache nor leave entries in it)."""

import atexit
import os
import shutil
import tempfile

_SESSION_CACHE = tempfile.mkdtemp(prefix="whirlflutter-test-cache-")
os.environ["WHIRLFLUTTER_CACHE_DIR"] = _SESSION_CACHE
atexit.register(shutil.rmtree, _SESSION_CACHE, ignore_errors=True)
