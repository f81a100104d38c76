"""The errors and exit statuses of a run of the node graph (no ROS here)."""

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class RunError(RuntimeError):
    """The run failed; the message names the node and what happened."""
