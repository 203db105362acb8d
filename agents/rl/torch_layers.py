"""Torch layers of the policy-gradient learners, in their own module because a class
that subclasses ``torch.nn.Module`` needs torch when it is defined: :mod:`agents.rl.pg`
imports this module only when it builds a network, so listing learners never imports torch."""

from __future__ import annotations

import torch
from torch import nn

__all__ = ["Preferences"]


class Preferences(nn.Module):
    """A network of no input: one learned output per unit, the same for every row."""

    def __init__(self, n_out: int) -> None:
        super().__init__()
        self.bias = nn.Parameter(torch.zeros(n_out))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.bias.expand(x.shape[0], -1)
