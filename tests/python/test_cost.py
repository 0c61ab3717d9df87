"""Cost learning from Python: a feedback set from numpy arrays, fits with solver backends by
name, predictions, files, errors."""

import numpy as np
import pytest

import rlsf


def line_feedback(seed=0, segments=200, length=5):
    """States x in [0, 1]^2, unsafe iff x0 > 0.6, in segments of nearby states (a trajectory's
    stretch); a segment is unsafe iff one of its states is."""
    rng = np.random.default_rng(seed)
    feedback = rlsf.FeedbackSet(2)
    for _ in range(segments):
        centre = rng.uniform(0, 1, size=2)
        x = np.clip(centre + rng.normal(0, 0.02, size=(length, 2)), 0, 1).astype(np.float32)
        costs = (x[:, 0] > 0.6).astype(np.float64)
        feedback.add_segment(x, bool(costs.any()), costs)
    return feedback


def test_feedback_set_from_arrays():
    feedback = line_feedback(segments=10, length=4)
    assert (feedback.dimension, feedback.rows, feedback.segments, len(feedback)) == (2, 40, 10, 10)
    assert feedback.features.dtype == np.float32 and feedback.features.shape == (40, 2)
    assert feedback.unsafe_rows.dtype == np.bool_
    # Each state carries its segment's label.
    labels = feedback.unsafe_rows.reshape(10, 4)
    assert (labels == labels[:, :1]).all()
    assert np.array_equal(feedback.true_costs, (feedback.features[:, 0] > 0.6).astype(float))


@pytest.mark.parametrize("solver", ["adam", "ceres-lbfgs", "nlopt-lbfgs", "ipopt"])
def test_fit_with_each_solver_learns_the_unsafe_region(solver):
    feedback = line_feedback(seed=1)
    model = rlsf.fit_cost(feedback, model="mlp" if solver == "adam" else "logistic",
                          solver=solver, seed=3, iterations=2000 if solver == "adam" else 0)
    assert model.input_dim == 2 and model.fit_report["solver"] == solver
    test = np.random.default_rng(9).uniform(0, 1, size=(2000, 2)).astype(np.float32)
    p_safe, c_hat = model.predict(test)
    assert p_safe.dtype == np.float32 and c_hat.dtype == np.bool_ and p_safe.shape == (2000,)
    truth = test[:, 0] > 0.6
    # Segment labels over-estimate the cost near the boundary (Proposition 1), yet far from it
    # the classifier must be right: accuracy on states at least 0.1 away from x0 = 0.6.
    clear = np.abs(test[:, 0] - 0.6) > 0.1
    accuracy = np.mean(c_hat[clear] == truth[clear])
    assert accuracy > 0.9, f"{solver}: accuracy {accuracy:.3f} away from the boundary"
    assert np.array_equal(c_hat, p_safe < model.threshold)


def test_save_and_load_give_the_same_predictions(tmp_path):
    feedback = line_feedback(seed=2, segments=50)
    model = rlsf.fit_cost(feedback, model="mlp", hidden=[16, 16], seed=1, iterations=50)
    path = tmp_path / "cost.model"
    model.save(str(path))
    loaded = rlsf.load_cost_model(path)
    assert loaded.description == model.description and loaded.threshold == model.threshold
    states = feedback.features
    assert np.array_equal(loaded.predict(states)[0], model.predict(states)[0])
    csv = tmp_path / "feedback.csv"
    feedback.write_csv(str(csv))
    again = rlsf.read_feedback(csv)
    assert np.array_equal(again.features, feedback.features)
    assert np.array_equal(again.unsafe_rows, feedback.unsafe_rows)


def test_the_same_fit_as_the_cli(tmp_path, rlsf_binary):
    import subprocess
    feedback = line_feedback(seed=4, segments=40)
    csv = tmp_path / "feedback.csv"
    feedback.write_csv(str(csv))
    out = tmp_path / "cli.model"
    subprocess.run([str(rlsf_binary), "fit-cost", "--feedback", str(csv), "--model", "mlp",
                    "--hidden", "8,8", "--seed", "5", "--iterations", "30", "--out", str(out)],
                   check=True, capture_output=True)
    model = rlsf.fit_cost(rlsf.read_feedback(csv), model="mlp", hidden=[8, 8], seed=5,
                          iterations=30)
    cli = rlsf.load_cost_model(out)
    assert np.array_equal(cli.predict(feedback.features)[0], model.predict(feedback.features)[0])


def test_cost_errors():
    feedback = rlsf.FeedbackSet(2)
    with pytest.raises(ValueError, match=r"features: got 'float64 of shape \(3, 2\)', expected float32"):
        feedback.add_segment(np.zeros((3, 2)), True)
    with pytest.raises(ValueError, match=r"expected float32 of shape \(n, 2\)"):
        feedback.add_segment(np.zeros((3, 4), dtype=np.float32), True)
    with pytest.raises(ValueError, match="true_costs"):
        feedback.add_segment(np.zeros((3, 2), dtype=np.float32), True, np.zeros(2))
    with pytest.raises(ValueError, match="at least one segment"):
        rlsf.fit_cost(feedback)
    feedback.add_segment(np.zeros((3, 2), dtype=np.float32), True)
    with pytest.raises(ValueError, match="solver"):
        rlsf.fit_cost(feedback, solver="adma")
    with pytest.raises(ValueError, match="model"):
        rlsf.fit_cost(feedback, model="forest")
    with pytest.raises(ValueError, match="loss"):
        rlsf.fit_cost(feedback, loss="hinge")
    with pytest.raises(FileNotFoundError):
        rlsf.load_cost_model("/nonexistent/cost.model")
    with pytest.raises(FileNotFoundError):
        rlsf.read_feedback("/nonexistent/feedback.csv")


def test_listings():
    assert "adam" in rlsf.solvers() and "ipopt" in rlsf.solvers()
    assert rlsf.selectors() == ["novelty", "random", "entropy", "disagreement"]
    assert "rlsf" in rlsf.algorithms() and "point_circle" in rlsf.tasks()
