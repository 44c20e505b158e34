"""interplay: multi-agent reinforcement learning for interacting humanoid robots.

The heavy lifting happens in the Rust native module ``interplay._core``.
"""

from interplay._core import __version__, version

__all__ = ["__version__", "version"]
