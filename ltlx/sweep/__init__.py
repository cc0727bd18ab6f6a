"""Multi-seed, multi-method studies: experiments × seeds × `--set` grids, each trial one `ltlx train`
run folder, on a local process pool or a Ray cluster, then the comparison of what finished.

- `grid`: the study as pure data (seed lists, `--set` grids, trial ids);
- `plan`: the resolved trials, the sweep folder's layout and its record sweep.json;
- `jobs`: the processes of a sweep (train, final evaluation, reference levels) and their files;
- `backends` / `ray_backend`: where the processes run; `child`: their entry point;
- `runner`: scheduling, retries, resume, the status table (`status`);
- `compare`: the comparison files; `study`: all of it, in order (`run_sweep`).

`ltlx sweep` (`ltlx.cli.sweep_cmd`) is the command line over it.
"""
