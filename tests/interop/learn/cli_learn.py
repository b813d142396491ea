#!/usr/bin/python3
"""`gripkit learn` (train, eval, crossval) and `gripkit plan --ranker` on trial_fixture files.

Checks --help, one-line exit-2 errors for bad input, per-epoch progress, that the same seed trains the same
model, that python3-torch opens a model file (torch.jit.load), finds the recorded layout and dataset, and
recomputes gripkit's success scores from the trial file by the layout docs/learning.md documents, and that
plan ranks with a model and refuses a model of the wrong kind.
Usage: cli_learn.py GRIPKIT TRIAL_FIXTURE
"""
import csv
import json
import pathlib
import random
import sys
import tempfile

import h5py
import numpy as np
import torch

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "support"))
from cli_checks import check, finish, one_line_error, run  # noqa: E402


def features(t):
    """The feature rows of the face trials of /trials `t`, as docs/learning.md lays them out."""
    face = t["has_face"][:] == 1
    grid = t["projection"][:][face].astype(np.float64)
    size = t["face_size_m"][:][face]
    along_u = (t["closing_axis"][:][face] % 2 == 0).astype(np.float64)
    w, x, y, _ = t["grasp_pose_wxyz"][:][face].T
    approach_z = 1 - 2 * (x * x + y * y)
    opening = t["opening_m"][:][face]
    width = np.where(along_u == 1, size[:, 0], size[:, 1])
    rows = np.concatenate([grid, size, along_u[:, None], approach_z[:, None], opening[:, None], width[:, None]], 1)
    return rows, t["key"][:][face]


def mlp_scores(model, rows):
    x = (torch.tensor(rows, dtype=torch.float32) - model.input_mean) / model.input_std
    p = dict(model.named_parameters())
    for k in range(3):
        x = x @ p[f"net.mlp.{2 * k}.weight"].T + p[f"net.mlp.{2 * k}.bias"]
        if k < 2:
            x = torch.relu(x)
    return torch.sigmoid(x[:, 0]).detach().numpy()


def box_cloud(path):
    random.seed(3)
    ex, ey, ez = 0.06, 0.05, 0.08
    out = []
    for _ in range(4000):
        f = random.randrange(6)
        u, v = random.uniform(-.5, .5), random.uniform(-.5, .5)
        s = 0.5 if f % 2 == 0 else -0.5
        p = [(s * ex, u * ey, v * ez), (u * ex, s * ey, v * ez), (u * ex, v * ey, s * ez)][f // 2]
        out.append("%f %f %f" % (p[0], p[1], p[2] + ez / 2))
    path.write_text("\n".join(out) + "\n")


def main():
    gripkit, fixture = sys.argv[1:3]
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = pathlib.Path(tmp_name)
        data = tmp / "trials.h5"
        check(run(fixture, "--out", data, "--objects", "box,mug,cup,can", "--seeds", "2", "--per", "8").returncode == 0,
              "fixture writes a trial file")

        r = run(gripkit, "learn", "--help")
        check(r.returncode == 0 and all(s in r.stdout for s in ("train", "eval", "crossval")), "learn --help lists")
        for sub, opt in (("train", "--model"), ("eval", "--scores"), ("crossval", "--folds")):
            r = run(gripkit, "learn", sub, "--help")
            check(r.returncode == 0 and opt in r.stdout, f"learn {sub} --help lists {opt}")
        check(run(gripkit, "learn").returncode == 2, "learn without a subcommand is exit 2")

        model = tmp / "m.pt"
        one_line_error(run(gripkit, "learn", "train", "--dataset", tmp / "none.h5", "--model", "success-mlp", "--out", model), 2,
                       "none.h5", "a missing dataset")
        one_line_error(run(gripkit, "learn", "train", "--dataset", data, "--model", "svm", "--out", model), 2,
                       "unknown model 'svm'", "an unknown model kind")
        one_line_error(run(gripkit, "learn", "train", "--dataset", data, "--model", "cnn", "--out", model,
                           "--exclude-object", "teapot"), 2, "no trial of object 'teapot'", "excluding an absent object")
        (tmp / "junk.pt").write_text("not a model\n")
        one_line_error(run(gripkit, "learn", "eval", "--dataset", data, "--model", tmp / "junk.pt"), 2,
                       "not a readable gripkit grasp model", "a model file that is not one")

        r = run(gripkit, "learn", "train", "--dataset", data, "--model", "success-mlp", "--out", model, "--epochs", "4",
                "--seed", "3", "--exclude-object", "can")
        check(r.returncode == 0 and model.exists(), "train writes the model")
        epochs = [ln for ln in r.stderr.splitlines() if "epoch" in ln and "validation loss" in ln]
        check(len(epochs) == 4 and "epoch 4/4" in epochs[-1], f"one progress line per epoch: {epochs}")
        again = tmp / "again.pt"
        check(run(gripkit, "learn", "train", "--dataset", data, "--model", "success-mlp", "--out", again, "--epochs", "4",
                  "--seed", "3", "--exclude-object", "can", "-q").returncode == 0, "train again with the same seed")

        scores, scores_again = tmp / "s.csv", tmp / "s2.csv"
        out_json, png = tmp / "eval.json", tmp / "eval.png"
        r = run(gripkit, "learn", "eval", "--dataset", data, "--model", model, "--json", out_json, "--png", png,
                "--scores", scores, "--candidates", "all")
        check(r.returncode == 0 and png.stat().st_size > 1000, "eval writes the PNG")
        j = json.loads(out_json.read_text())
        check([x["ranker"] for x in j["rankers"]] == ["heuristic", "analytic eps", "success-mlp"], "eval compares three rankers")
        check(run(gripkit, "learn", "eval", "--dataset", data, "--model", again, "--scores", scores_again).returncode == 0,
              "eval of the second model")
        check(scores.read_text() == scores_again.read_text(), "the same seed trains the same model")

        m = torch.jit.load(str(model))
        check(m.format == "gripkit grasp model" and m.kind == "success-mlp", "python3-torch opens the model")
        check(m.feature_layout.startswith("grid15x15_rowmajor[225],face_u_m,face_v_m,box_depth_m"), "layout recorded")
        check(str(data) in m.origin and "without can" in m.origin, f"dataset recorded: {m.origin}")
        check(tuple(m.input_mean.shape) == (232,), "normalisation of 232 inputs")
        with h5py.File(data, "r") as f:
            rows, keys = features(f["trials"])
        ours = mlp_scores(m, rows)
        theirs = {int(row["key"]): float(row["score"]) for row in csv.DictReader(open(scores))}
        diff = max(abs(ours[i] - theirs[int(k)]) for i, k in enumerate(keys))
        check(len(theirs) == len(keys) and diff < 1e-5, f"python recomputes gripkit's scores (max difference {diff:.2e})")

        a4 = tmp / "a4.pt"
        check(run(gripkit, "learn", "train", "--dataset", data, "--model", "a4-mlp", "--out", a4, "--epochs", "3",
                  "-q").returncode == 0, "train the 228-30-3 network")
        check(sum(p.numel() for p in torch.jit.load(str(a4)).parameters()) == 228 * 30 + 30 + 30 * 3 + 3, "228-30-3")

        r = run(gripkit, "learn", "crossval", "--dataset", data, "--models", "a4-mlp,success-mlp", "--epochs", "2",
                "--json", tmp / "cv.json", "--markdown", tmp / "cv.md", "--figures", tmp / "fig")
        cv = json.loads((tmp / "cv.json").read_text())
        check(r.returncode == 0 and cv["leave_one_object_out"] and cv["folds"] == 4, "crossval leaves one object out")
        check(r.stderr.count("fold") == 8, "crossval reports each fold")
        check([x["ranker"] for x in cv["candidates_valid"]] == ["heuristic", "analytic eps", "a4-mlp", "success-mlp"],
              "crossval compares the baselines and the models")
        check(all((tmp / "fig" / n).exists() for n in ("learning-roc-valid.png", "learning-roc-all.png", "learning-curves.png")),
              "crossval figures")

        cloud = tmp / "box.xyz"
        box_cloud(cloud)
        r = run(gripkit, "plan", "--input", cloud, "--ranker", "learned", "--model", model)
        check(r.returncode == 0 and f"ranked by {model}" in r.stdout, "plan ranks with a success model")
        r = run(gripkit, "plan", "--input", cloud, "--ranker", "a4", "--model", a4, "--json", tmp / "plan.json")
        check(r.returncode == 0 and json.loads((tmp / "plan.json").read_text())["ranker"] == "a4", "plan ranks with a4")
        shipped = pathlib.Path(__file__).resolve().parents[3] / "data/models/box-face-success.pt"
        r = run(gripkit, "plan", "--input", cloud, "--ranker", "learned", "--model", shipped)
        check(r.returncode == 0 and "ranked by" in r.stdout, "the shipped model still loads and ranks")
        one_line_error(run(gripkit, "plan", "--input", cloud, "--ranker", "learned"), 2, "needs --model", "a ranker without model")
        one_line_error(run(gripkit, "plan", "--input", cloud, "--ranker", "a4", "--model", model), 2, "needs an a4-mlp",
                       "a success model for the a4 ranker")
    finish()


if __name__ == "__main__":
    main()
