"""The torch actor-critic that sabp's kernels reproduce: the tests' reference for the
forward pass, the gradient, the initialisation and the policy files. Only tests build it (the
package runs torch-free), so it lives here."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from sabp.policy import WEIGHT_NAMES


def build_network(n_in: int, hidden: tuple[int, int], n_actions: int):
    """The torch actor-critic: shared tanh body, softmax-logit head and value head (the
    parameters' names are sabp.policy.WEIGHT_NAMES)."""
    class ActorCritic(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.body = nn.Sequential(nn.Linear(n_in, hidden[0]), nn.Tanh(),
                                      nn.Linear(hidden[0], hidden[1]), nn.Tanh())
            self.policy_head = nn.Linear(hidden[1], n_actions)
            self.value_head = nn.Linear(hidden[1], 1)

        def forward(self, states: torch.Tensor):
            h = self.body(states)
            return self.policy_head(h), self.value_head(h)[:, 0]

    return ActorCritic()


def numpy_views(net) -> dict[str, np.ndarray]:
    """numpy arrays sharing memory with the network's parameters (they follow each update)."""
    state = dict(net.named_parameters())
    return {k: state[k].detach().numpy() for k in WEIGHT_NAMES}
