"""Result: what simulate() and run() return."""


class Result:
    """A run's record: t, zs (steps+1), z (steps+1 by n) as numpy arrays, metrics as the dict
    of dsr-sim --metrics-json. From run(): bit_identical (None in real time) and run_dir too."""

    def __init__(self, t, zs, z, metrics, bit_identical=None, run_dir=None):
        self.t, self.zs, self.z, self.metrics = t, zs, z, metrics
        self.bit_identical, self.run_dir = bit_identical, run_dir

    def __repr__(self):
        steps = self.metrics.get("settling_steps")
        return (f"Result(n={self.z.shape[1]}, steps={self.z.shape[0] - 1}, settling_steps={steps}"
                + ("" if self.run_dir is None else f", bit_identical={self.bit_identical}, run_dir={self.run_dir!r}")
                + ")")
