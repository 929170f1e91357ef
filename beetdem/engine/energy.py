"""Elastic energy of the contacts, computed when it is asked for.

The time step does not store it: every contact keeps its overlap δ and its tangential
history (δt, St) anyway, and :func:`beetdem.engine.contact_law.elastic_energy` gives the
energy from them with the contact law's own expressions — bitwise what the law computes
in the step.  One pass over the pairs and the occupied wall slots, O(contacts).
"""

from beetdem._jit import kernel
from beetdem.engine.contact_law import P_ESTAR, elastic_energy


@kernel
def contact_energies(n_pairs, pair_i, pair_j, elem_radius, elem_body, body_mat, wall_mat,
                     pair_table, pair_delta, pair_hist, slot_n, slot_wall, slot_delta, slot_hist,
                     pair_energy, slot_energy):
    """Fill pair_energy[:n_pairs] and slot_energy[e, :slot_n[e]] [J] (a candidate pair that
    does not overlap has δ = 0 and an empty history, so 0 J); R* as in the step (a wall: the
    element's radius)."""
    for p in range(n_pairs):
        i = pair_i[p]
        j = pair_j[p]
        rstar = elem_radius[i] * elem_radius[j] / (elem_radius[i] + elem_radius[j])
        estar = pair_table[body_mat[elem_body[i]], body_mat[elem_body[j]], P_ESTAR]
        pair_energy[p] = elastic_energy(estar, rstar, pair_delta[p], pair_hist[p, 0],
                                        pair_hist[p, 1], pair_hist[p, 2], pair_hist[p, 3])
    for e in range(slot_n.shape[0]):
        mb = body_mat[elem_body[e]]
        for s in range(slot_n[e]):
            estar = pair_table[mb, wall_mat[slot_wall[e, s]], P_ESTAR]
            slot_energy[e, s] = elastic_energy(estar, elem_radius[e], slot_delta[e, s],
                                               slot_hist[e, s, 0], slot_hist[e, s, 1],
                                               slot_hist[e, s, 2], slot_hist[e, s, 3])
