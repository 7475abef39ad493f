"""Many runs of one experiment over a grid: axes, points, execution, store and resume, the table.

:mod:`.axes` spans the grid, :mod:`.points` configures and hashes each point, :mod:`.worker`
simulates a task and returns its run directories, :mod:`.execution` runs tasks in-process, on a
process pool or on Dask, :mod:`.store` keeps the sweep folder resumable, :mod:`.table`
tabulates, and :mod:`.core` ties them together.
"""

__all__: list[str] = []
