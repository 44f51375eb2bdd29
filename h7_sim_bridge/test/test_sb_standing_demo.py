"""The standing demo (make demo): 5 s holding the reset pose."""

import json

from h7_sim_bridge import standing_demo


def test_standing_5s_height_and_tilt(tmp_path):
    rc = standing_demo.main(["--out", str(tmp_path), "--seconds", "5"])
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert rc == 0
    assert summary["standing"] is True
    assert summary["sim_time_s"] == 5.0
    assert summary["root_height_drift_m"] < 0.01
    assert summary["max_tilt_deg"] < 2.0
    assert abs(summary["root_height_m"] - 0.543) < 0.01
    assert summary["zmp_valid"]


def test_video_option_writes_gif(tmp_path):
    rc = standing_demo.main(["--out", str(tmp_path), "--seconds", "0.2", "--video",
                             "--fps", "20"])
    assert rc == 0
    gif = tmp_path / "standing.gif"
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    from PIL import Image

    im = Image.open(gif)
    assert im.n_frames >= 3
