"""cProfile of the rendered main job, the camera's share: the functions under Camera.sample sorted by
their cumulative time, and the whole run's top entries.  python camera_profile.py OUT [--set k=v ...]"""
import cProfile
import io
import pstats
import sys

from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

out_path, overrides = sys.argv[1], [a for a in sys.argv[2:] if a != "--set"]
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", overrides)
prof = cProfile.Profile()
prof.enable()
out = run_scenario(spec, raw, progress=False, plots=False)
prof.disable()
s = io.StringIO()
st = pstats.Stats(prof, stream=s)
st.sort_stats("cumulative").print_callees(r"camera.py:\d+\(_render\)")
st.sort_stats("cumulative").print_callees(r"camera/.*py:\d+\((_render|measure_window|window_frame|analyse_window|draw_binned|_prescan|fires)\)")
st.sort_stats("tottime").print_stats(45)
open(out_path, "w").write(f"cpu_time_s {out.stats['cpu_time_s']}\n" + s.getvalue())
s = io.StringIO()
pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(r"components/camera/", 40)
open(out_path, "a").write("\n# components/camera/ functions by their own time\n" + s.getvalue())
