#!/usr/bin/python3
"""A Fig. 4-style figure of one real JIGSAWS trial: the labelled gestures (coloured spans) against the
boundaries fulcrum-segment detected (vertical lines), over time, with both slave grippers' angles and
both tools' speeds. Reads the JIGSAWS task folder and fulcrum-segment's --jigsaws JSON.
Uses Debian's matplotlib (/usr/bin/python3).

usage: /usr/bin/python3 scripts/plot_segment.py DIR SEGMENT.json TRIAL OUT.png
  e.g. build/examples/fulcrum-segment --jigsaws ../shared/data/jigsaws/Knot_Tying --loso --out out/loso.json
       /usr/bin/python3 scripts/plot_segment.py ../shared/data/jigsaws/Knot_Tying out/loso.json \\
           Knot_Tying_D001 docs/figures/skill_jigsaws_segmentation.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    if len(sys.argv) != 5:
        print(__doc__)
        sys.exit(2)
    folder, seg_file, trial, out = sys.argv[1:]
    with open(seg_file) as f:
        seg = json.load(f)
    rec = next((t for t in seg["trials"] if t["name"] == trial), None)
    if rec is None:
        sys.exit(f"plot_segment.py: {trial} is not in {seg_file}")
    rate = seg["rate"]
    k = np.loadtxt(f"{folder}/kinematics/AllGestures/{trial}.txt")
    gestures = [ln.split() for ln in open(f"{folder}/transcriptions/{trial}.txt") if ln.strip()]
    t = np.arange(len(k)) / rate
    fig, axes = plt.subplots(3, 1, figsize=(13, 7), sharex=True,
                             gridspec_kw={"height_ratios": [0.5, 1, 1]})
    labels = sorted({g[2] for g in gestures}, key=lambda s: int(s[1:]))
    colors = {g: plt.cm.tab10(i % 10) for i, g in enumerate(labels)}
    for a, b, g in gestures:
        t0, t1 = (int(a) - 1) / rate, int(b) / rate
        for ax in axes:
            ax.axvspan(t0, t1, color=colors[g], alpha=0.18, lw=0)
        axes[0].text(0.5 * (t0 + t1), 0.5, g, ha="center", va="center", fontsize=8)
    truth = [(int(g[0]) - 1) / rate for g in gestures[1:]]
    detected = [(f - 1) / rate for f in rec["boundaries"]]
    axes[0].vlines(truth, 0.0, 0.45, color="k", lw=1.5, label="labelled boundary")
    axes[0].vlines(detected, 0.55, 1.0, color="tab:red", lw=1.5, label="detected boundary")
    axes[0].set_yticks([])
    axes[0].set_ylim(0, 1)
    axes[0].legend(loc="upper right", fontsize=8, ncol=2)
    score = rec["score"]
    axes[0].set_title(f"{trial} ({seg.get('model', seg['method'])}): F1 {score['0.5']['f1']:.2f} at ±0.5 s, "
                      f"{score['1.0']['f1']:.2f} at ±1 s; gripper only "
                      f"{rec['gripper_only']['0.5']['f1']:.2f} / {rec['gripper_only']['1.0']['f1']:.2f}")
    for name, off, color in (("left", 38, "tab:blue"), ("right", 57, "tab:orange")):
        axes[1].plot(t, k[:, off + 18], color=color, lw=1, label=f"{name} gripper")
        speed = np.linalg.norm(np.gradient(k[:, off:off + 3], axis=0), axis=1) * rate * 1e3
        axes[2].plot(t, speed, color=color, lw=0.8, label=f"{name} tool")
    for ax in axes[1:]:
        for x in detected:
            ax.axvline(x, color="tab:red", lw=0.8, alpha=0.7)
        ax.legend(loc="upper right", fontsize=8)
    axes[1].set_ylabel("gripper angle [rad]")
    axes[2].set_ylabel("speed [mm/s]")
    axes[2].set_ylim(0, np.percentile(np.concatenate([axes[2].lines[0].get_ydata(),
                                                      axes[2].lines[1].get_ydata()]), 99.5))
    axes[2].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
