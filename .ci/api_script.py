"""The Python API as a new user's script uses it (run by .ci/wheel-check from an empty folder).

Every warning is an error here: the script must run clean.
"""

import warnings

warnings.simplefilter("error")

import nwn  # noqa: E402

print("nwn", nwn.__version__)
walk = nwn.run(velocity=30, duration=5, out="api_walk", progress=False)
again = nwn.load_run("api_walk")
frame = again.to_dataframe()
trace = again.trace
assert list(frame.index) == list(trace["leg"].values), (frame.index, trace["leg"].values)
assert trace["swing"].dims == ("time", "leg") and trace.sizes["time"] == 500
sweep = nwn.sweep(velocity=[20, 40], duration=5, workers=2, out="api_sweep", progress=False)
assert [row["velocity"] for row in sweep.rows] == [20.0, 40.0] and len(sweep.runs) == 2
comparison = nwn.compare(sweep.runs[0], sweep.runs[1], bootstrap=200)
assert "net speed" in comparison.to_dataframe().index
page = nwn.report(walk)
assert page.is_file() and page.stat().st_size > 10_000
print(f"api script: a 5 s walk ({frame.shape[0]} legs), a sweep of {len(sweep.rows)} velocities, "
      f"a comparison of {len(comparison.metrics)} metrics, the report {page}")
