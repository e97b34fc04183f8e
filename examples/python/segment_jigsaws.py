#!/usr/bin/env python3
"""Gesture boundaries of a JIGSAWS trial against its labels: the learned boundary scorer and the
gripper-events-only baseline, scored at +-1 s, and a figure of both arms' gripper angle and tip speed
with the labelled gestures shaded and the detected boundaries drawn.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/segment_jigsaws.py \\
        --jigsaws ../shared/data/jigsaws/Knot_Tying --trial Knot_Tying_B001 [--out DIR]
    PYTHONPATH=build/python /usr/bin/python3 examples/python/segment_jigsaws.py KINEMATICS.txt TRANSCRIPTION.txt

With --jigsaws the scorer is trained leave-one-subject-out: on the folder's other subjects only, so
the trial's own subject is never seen (the shipped scorer was trained on every dev subject). With two
files it uses the shipped scorer (data/skill/jigsaws_boundary_scorer.json) or --model.
"""
import argparse
import pathlib

import numpy as np

import fulcrum
from fulcrum import io, skill

SOURCE = pathlib.Path(__file__).resolve().parents[2]


def pick_trial(args):
    """(the trial, its transcription file, the scorer, how the scorer was made)."""
    if args.jigsaws:
        trials = skill.load_jigsaws_trials(args.jigsaws)
        if not trials:
            raise SystemExit(f"{args.jigsaws}: no labelled trial")
        names = [t.name for t in trials]
        name = args.trial or names[0]
        if name not in names:
            raise SystemExit(f"{name}: not a trial of {args.jigsaws} ({', '.join(names)})")
        trial = trials[names.index(name)]
        train = [t for t in trials if t.subject != trial.subject]
        if not train:
            raise SystemExit(f"{args.jigsaws}: leave-one-subject-out needs trials of a second subject")
        subjects = "".join(sorted({t.subject for t in train}))
        files = {f["name"]: f for f in io.find_jigsaws_trials(args.jigsaws)}
        return (trial, files[name]["transcription"], skill.train_boundary_scorer(train),
                f"trained on subjects {subjects} ({len(train)} trials)")
    if len(args.files) != 2:
        raise SystemExit("give KINEMATICS.txt TRANSCRIPTION.txt, or --jigsaws DIR [--trial NAME]")
    trial = skill.load_jigsaws_trial(args.files[0], args.files[1])
    model = args.model or str(SOURCE / "data/skill/jigsaws_boundary_scorer.json")
    return trial, args.files[1], skill.load_boundary_scorer(model), pathlib.Path(model).name


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("files", nargs="*", help="KINEMATICS.txt TRANSCRIPTION.txt")
    parser.add_argument("--jigsaws", help="a JIGSAWS task folder (kinematics/AllGestures, transcriptions)")
    parser.add_argument("--trial", help="with --jigsaws: the trial (default: the first)")
    parser.add_argument("--model", help="with two files: a boundary scorer file")
    parser.add_argument("--out", default="out/python_segment", help="where the figure goes")
    parser.add_argument("--no-figure", action="store_true", help="score only")
    args = parser.parse_args()
    trial, transcription, scorer, made = pick_trial(args)
    demo = trial.demo
    ours = skill.boundary_times(skill.segment_with_scorer(demo, scorer))
    base = skill.gripper_baseline(demo)
    truth = trial.boundaries
    s, b = skill.score_boundaries(ours, truth, 1.0), skill.score_boundaries(base, truth, 1.0)
    print(f"{trial.name}: {len(truth)} labelled boundaries; scorer ({made}) {len(ours)} detected, "
          f"F1 {s.f1:.3f} at +-1 s (P {s.precision:.3f}, R {s.recall:.3f}); gripper only {len(base)}, F1 {b.f1:.3f}")
    if args.no_figure:
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 1, figsize=(11, 7), sharex=True)
    starts = np.concatenate([[0.0], truth])
    t_end = demo.arms[0].time[-1]
    ends = np.concatenate([truth, [t_end]])
    for ax in axes:
        for k, (a, e) in enumerate(zip(starts, ends)):
            ax.axvspan(a, e, color="0.85" if k % 2 else "0.95", lw=0)
    rate = 1.0 / np.median(np.diff(demo.arms[0].time))
    for start, end, label in io.read_jigsaws_transcription(transcription):
        axes[0].text(0.5 * (start + end - 2) / rate, 1.02, label, transform=axes[0].get_xaxis_transform(),
                     ha="center", va="bottom", fontsize=7)
    for arm, colour in zip(demo.arms, ("tab:blue", "tab:orange")):
        speed = np.linalg.norm(np.gradient(arm.position, arm.time, axis=0), axis=1)
        axes[0].plot(arm.time, np.degrees(arm.jaw), color=colour, lw=1, label=f"{arm.name} gripper")
        axes[1].plot(arm.time, 1e3 * speed, color=colour, lw=1, label=f"{arm.name} tip speed")
    p = scorer.probability(skill.boundary_features(demo))
    axes[2].plot(demo.arms[0].time, p, color="k", lw=1, label="boundary probability")
    axes[2].axhline(scorer.threshold, color="k", ls=":", lw=0.8)
    for ax in axes:
        for x in truth:
            ax.axvline(x, color="tab:green", lw=1.2, alpha=0.8)
        for x in ours:
            ax.axvline(x, color="tab:red", lw=1, ls="--")
        for x in base:
            ax.axvline(x, color="tab:purple", lw=0.8, ls=":")
    axes[0].set_ylabel("gripper [deg]")
    axes[1].set_ylabel("tip speed [mm/s]")
    axes[2].set_ylabel("p(boundary)")
    axes[2].set_xlabel("time [s]")
    axes[0].legend(fontsize=8, loc="upper right")
    axes[1].legend(fontsize=8, loc="upper right")
    axes[2].plot([], [], color="tab:green", label="labelled boundary")
    axes[2].plot([], [], color="tab:red", ls="--", label=f"scorer (F1 {s.f1:.2f})")
    axes[2].plot([], [], color="tab:purple", ls=":", label=f"gripper only (F1 {b.f1:.2f})")
    axes[2].legend(fontsize=8, loc="upper right", ncol=2)
    fig.suptitle(f"fulcrum {fulcrum.__version__}: {trial.name}, labelled gestures shaded; scorer {made}", y=0.995)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    path = out / f"segment_{trial.name}.png"
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
