"""An independent numpy reference of the paper's DSR recursion (docs/paper.md, docs/delay.md):

    v_i[k]   = gamma (K_ii Z_i[k] - sum_j a_ij Z_j[k-D])        (a_ij = -K_ij, ascending j)
    Z_i[k+1] = Z_i[k] - (v_i[k] + beta (v_i[k] - v_i[k-1])) + beta (Z_i[k] - Z_i[k-1])
               + (gamma B_i) Zs[k-D]                              (only where B_i != 0)

with v_i[-1] = v_i[0], Z_i[-1] = Z_i[0], and a neighbour's state and Zs D steps late,
Z_j[max(k - D, 0)]. The sums and products are taken in the order written, so the doubles are
the same as the core's, not merely close: the tests compare them exactly.
"""
import numpy as np


def simulate(K, B, z0, gamma, beta, zs, delay=0):
    n = K.shape[0]
    steps = len(zs) - 1
    # In-neighbours of each agent in ascending order, padded with weight 0 on agent 0: the sum
    # runs column by column, the same order per agent as a loop over its own in-links.
    neighbours = [[j for j in range(n) if j != i and K[i, j] != 0.0] for i in range(n)]
    width = max((len(js) for js in neighbours), default=0)
    index = np.zeros((n, width), dtype=int)
    weight = np.zeros((n, width))
    count = np.zeros(n, dtype=int)
    for i, js in enumerate(neighbours):
        count[i] = len(js)
        index[i, :len(js)] = js
        weight[i, :len(js)] = [-K[i, j] for j in js]
    self_weight = np.diag(K).copy()
    gamma_b = gamma * B
    pinned = B != 0.0
    z = np.empty((steps + 1, n))
    z[0] = z0
    z_prev, v_prev = z[0].copy(), None
    for k in range(steps):
        late = z[max(k - delay, 0)]
        total = np.zeros(n)
        for m in range(width):
            has = count > m  # adding a padded 0 * Z could turn -0.0 into +0.0: skip it
            total[has] = total[has] + weight[has, m] * late[index[has, m]]
        v = gamma * (self_weight * z[k] - total)
        if v_prev is None:
            v_prev = v
        nxt = z[k] - (v + beta * (v - v_prev)) + beta * (z[k] - z_prev)
        nxt[pinned] = nxt[pinned] + gamma_b[pinned] * zs[max(k - delay, 0)]
        z_prev, v_prev = z[k], v
        z[k + 1] = nxt
    return z
