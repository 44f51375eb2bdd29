"""Node plumbing shared by the walking packages (``node_util.run_node``, ``config_files``,
``messages``: stamp and orientation conversions)."""
