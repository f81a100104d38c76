"""The bodies of the ``laser-station`` subcommands (``laser_station/cli.py`` parses the command
line, holds the stop signals while a command starts and calls them).

- ``common``: exit statuses, the error line, checks of folder, file, domain-id and role flags,
  writing and printing a run's results;
- ``simulate``: ``simulate`` and ``reproduce``, in process;
- ``study``: ``sweep`` and ``montecarlo``;
- ``graph``: ``run``, ``node``, ``check-node`` and ``report`` (the ROS node graph and its bag);
- ``tables``: ``passes``, ``budget`` and ``schema``.
"""
