"""Print exact versions of the installable distributions in this environment (for constraints.txt).

`pip freeze` also lists the egg-info packages inside the ROS wheels (rclpy, std_msgs, ...), which are
not on PyPI and would not reinstall: only distributions that pip itself installed are printed.
"""

import json
import subprocess
import sys

inspect = json.loads(
    subprocess.run([sys.executable, "-m", "pip", "inspect"], capture_output=True, check=True).stdout
)
print(
    "# Exact versions of every installable distribution of a working environment (regenerate: make constraints)."
)
for dist in sorted(inspect["installed"], key=lambda d: d["metadata"]["name"].lower()):
    name, version = dist["metadata"]["name"], dist["metadata"]["version"]
    if dist.get("installer") and name.lower() not in ("pip", "setuptools", "wheel"):
        print(f"{name}=={version}")
