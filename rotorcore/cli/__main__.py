"""``python -m rotorcore.cli``; run in the job server when one is set (rotorcore.jobserver)."""

import os
import sys

if os.environ.get("ROTORCORE_JOBSERVER"):
    from rotorcore.jobserver import forward

    _status = forward(sys.argv[1:])
    if _status is not None:
        sys.exit(_status)

from rotorcore.cli import main  # noqa: E402

sys.exit(main())
