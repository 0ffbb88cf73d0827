"""How well the first- and second-order maps of `sens uncertainty` agree with its Monte Carlo.

Reads the JSON that `sens uncertainty ... --monte-carlo N --json FILE` writes and prints the
comparison the command made, beside what sampling noise alone would give, and the position
spreads. Standard library only:

    python3 agreement.py mc.json
"""

import json
import math
import sys


# [noise]
def sampling_noise(n, samples):
    """The whitened distances that N samples of an n-dimensional Gaussian show by chance alone:
    the sample mean is off by a N(0, P/N) error, whose whitened length is about sqrt(n / N); the
    sample covariance's whitened error matrix has entries of variance 2/N on the diagonal and 1/N
    off it, hence a Frobenius norm of about sqrt(n (n + 1) / N)."""
    return math.sqrt(n / samples), math.sqrt(n * (n + 1) / samples)
# [/noise]


# [report]
def report(path):
    with open(path) as f:
        u = json.load(f)
    mc, cmp = u["monte_carlo"], u["comparison"]
    n = len(u["x0"])
    noise_mean, noise_cov = sampling_noise(n, mc["samples"])
    sigma = {key: [math.sqrt(u[key]["covariance"][i][i]) for i in range(3)]
             for key in ("first_order", "second_order", "monte_carlo")}
    lines = [f"{mc['samples']} samples ({mc['failed']} failed), seed {mc['seed']}, propagated by {mc['sampler']}",
             f"{'':24}{'whitened: mean':>16}{'covariance':>12}   position mean off by"]
    for key, label in (("first_order", "first order (STM)"), ("second_order", "second order (STT)")):
        c = cmp[key]
        lines.append(f"{label:24}{c['mean_whitened']:>16.3g}{c['covariance_whitened']:>12.3g}"
                     f"   {c['mean_distance']:.3g} km")
    lines.append(f"{'sampling noise alone':24}{noise_mean:>16.2g}{noise_cov:>12.2g}")
    for key, label in (("first_order", "first order"), ("second_order", "second order"),
                       ("monte_carlo", "Monte Carlo")):
        lines.append(f"sigma x, y, z [km], {label + ':':14}" + "".join(f"{s:>8.1f}" for s in sigma[key]))
    return "\n".join(lines)
# [/report]


if __name__ == "__main__":
    print(report(sys.argv[1]))
