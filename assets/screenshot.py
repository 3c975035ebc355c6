"""Screenshot of a recording in the real Rerun viewer, headless (lavapipe), as in README.md.

Needs: pip install rerun-sdk==0.36.3; apt-get install mesa-vulkan-drivers libvulkan1.
Usage: python3 assets/screenshot.py cannula.rrd assets/default-scene.png [port]
The viewer binds to 127.0.0.1 only; the screenshot is taken after the start-up toasts fade.
"""
import subprocess, time, os, sys, signal
from rerun.experimental import ViewerClient
rrd, out = sys.argv[1], sys.argv[2]
port = sys.argv[3] if len(sys.argv) > 3 else "19876"
import rerun_cli, pathlib
binary = pathlib.Path(rerun_cli.__file__).parent / "rerun"
env = dict(os.environ, CI="1", VK_ICD_FILENAMES="/usr/share/vulkan/icd.d/lvp_icd.x86_64.json")
p = subprocess.Popen([str(binary), "--headless", "--renderer", "vulkan", "--bind", "127.0.0.1", "--port", port, rrd, "--window-size", "1600x900"], env=env, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
try:
    time.sleep(4)
    c = ViewerClient.connect(f"rerun+http://127.0.0.1:{port}/proxy")
    time.sleep(8)
    c.save_screenshot(os.path.abspath(out))
    time.sleep(2)
finally:
    os.killpg(p.pid, signal.SIGTERM)
