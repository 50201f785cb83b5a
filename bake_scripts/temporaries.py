"""Who owns a temporary in a bake folder, and whether its owner is gone.

Every bake script writes its files under a temporary name and renames them
into place, so a killed renderer leaves a temporary, never half an image. On
a render farm many machines write into one shared bake folder, and two of
their renderers can have the same process ID (containers start theirs at the
same few numbers). A temporary is therefore named by its machine and its
process, `.tmp-HOST-PID-...` (work folders likewise: `work-HOST-PID`):

    owner()               -> "HOST-PID" of this process
    parse_owner(text)     -> (HOST, PID), or None when text is not an owner
    is_stale(text)        -> whether text names a process of this machine that
                             no longer runs

Only the machine that wrote a temporary can tell whether its writer still
runs, so a script removes only its own machine's stale temporaries and leaves
every other machine's alone; `sunlapse bake` removes whatever is left once
the bake is complete (docs/farm.md, "What the farm leaves in DIR").

Plain Python: povray_render.py runs outside Blender.
"""

import os
import re
import socket

_OWNER = re.compile(r"(?P<host>[A-Za-z0-9._-]+)-(?P<pid>\d+)")


def _this_host():
    # A host name outside [A-Za-z0-9._-] (rare, but allowed by some
    # resolvers) must not put a separator or a glob character into a file name.
    return re.sub(r"[^A-Za-z0-9._-]", "_", socket.gethostname()) or "host"


def owner():
    """This process's owner tag, `HOST-PID`."""
    return f"{_this_host()}-{os.getpid()}"


def parse_owner(text):
    """(host, pid) of an owner tag, or None. The host may itself hold
    hyphens and digits (`node-12-345`: host `node-12`, pid 345)."""
    match = _OWNER.fullmatch(text)
    if not match:
        return None
    return match.group("host"), int(match.group("pid"))


def is_stale(text):
    """Whether the owner tag names a process of this machine that no longer
    runs. Another machine's process, a live one, one that is not ours to
    signal, and text that is no owner tag are not stale."""
    parsed = parse_owner(text)
    if parsed is None or parsed[0] != _this_host():
        return False
    try:
        os.kill(parsed[1], 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False  # someone else's live process
    return False
