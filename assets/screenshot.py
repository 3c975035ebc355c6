"""Screenshot of a scene in the real Rerun viewer, headless (lavapipe), as in README.md.

Needs: rerun-sdk==0.36.3 (e.g. the venv .ci/run makes: ~/.cache/cannula-venv/bin/python);
apt-get install mesa-vulkan-drivers libvulkan1.

Usage: python assets/screenshot.py SCENE OUT.png [--step K] [--port P]
  SCENE   an embedded scene name or a scene file, rendered with the current code
          (`cargo run --release -- render SCENE --until-step K`), or an existing .rrd
  --step  show the state at step K: the recording holds steps 0..=K and the viewer follows
          the last one (default: the whole run, cursor on its last step)
The viewer binds to 127.0.0.1 only; the screenshot is taken after the start-up toasts fade.
"""
import argparse, os, pathlib, signal, subprocess, sys, tempfile, time

import rerun_cli
from rerun.experimental import ViewerClient

ap = argparse.ArgumentParser()
ap.add_argument("scene")
ap.add_argument("out")
ap.add_argument("--step", type=int)
ap.add_argument("--port", default="19876")
a = ap.parse_args()

if a.scene.endswith(".rrd"):
    rrd = a.scene
else:
    rrd = os.path.join(tempfile.mkdtemp(), "shot.rrd")
    cmd = ["cargo", "run", "--release", "-q", "--", "render", a.scene, "-o", rrd]
    if a.step is not None:
        cmd += ["--until-step", str(a.step)]
    subprocess.run(cmd, check=True)

binary = pathlib.Path(rerun_cli.__file__).parent / "rerun"
env = dict(os.environ, CI="1", RERUN_ANALYTICS="0", VK_ICD_FILENAMES="/usr/share/vulkan/icd.d/lvp_icd.x86_64.json")
p = subprocess.Popen(
    [str(binary), "--headless", "--renderer", "vulkan", "--bind", "127.0.0.1", "--port", a.port, rrd,
     "--window-size", "1600x900"],
    env=env, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
try:
    time.sleep(4)
    c = ViewerClient.connect(f"rerun+http://127.0.0.1:{a.port}/proxy")
    time.sleep(8)
    c.save_screenshot(os.path.abspath(a.out))
    time.sleep(2)
finally:
    os.killpg(p.pid, signal.SIGTERM)
if not os.path.exists(a.out):
    sys.exit(f"no screenshot written to {a.out}")
