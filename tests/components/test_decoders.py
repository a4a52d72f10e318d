"""The two decoders: shapes, output ranges and the paper's 2 x 32 hidden layers."""

from __future__ import annotations

import pytest
import torch

from mute_slam.components import ColorDecoder, MLPDecoder, TSDFDecoder, onednn_mlp


def test_paper_shapes_and_ranges():
    tsdf, color = TSDFDecoder(32), ColorDecoder(32)
    linears = [m for m in tsdf.net if isinstance(m, torch.nn.Linear)]
    assert [(m.in_features, m.out_features) for m in linears] == [(32, 32), (32, 32), (32, 1)]
    x = torch.randn(100, 32) * 100
    assert tsdf(x).shape == (100, 1) and bool((tsdf(x).abs() <= 1).all())
    rgb = color(x)
    assert rgb.shape == (100, 3) and bool(((rgb >= 0) & (rgb <= 1)).all())


def test_invalid_options_are_rejected():
    with pytest.raises(ValueError, match="activation"):
        MLPDecoder(32, activation="softplus")
    with pytest.raises(ValueError, match="in_dim"):
        TSDFDecoder(0)


@pytest.mark.parametrize("decoder_class, hidden_layers, weight_grads, n",
                         [(TSDFDecoder, 2, True, 3000), (ColorDecoder, 2, False, 3000), (TSDFDecoder, 0, True, 17),
                          (ColorDecoder, 1, True, 1)])
def test_onednn_layers_give_the_modules_values_and_gradients(decoder_class, hidden_layers, weight_grads, n):
    """The oneDNN path (MLPDecoder.onednn, off by default) against the nn.Sequential it stands in for: outputs, feature
    gradients and weight gradients, with and without weight gradients (tracking freezes the decoders)."""
    if not onednn_mlp.available():
        pytest.skip("this PyTorch build has no oneDNN linear")
    torch.manual_seed(0)
    decoder = decoder_class(32, n_hidden_layers=hidden_layers)
    for p in decoder.parameters():
        p.requires_grad_(weight_grads)
    x = torch.randn(n, 32) * 3
    grad = torch.randn(n, decoder.out_dim)
    results = []
    for onednn in (True, False):
        decoder.onednn = onednn
        features = x.clone().requires_grad_()
        out = decoder(features)
        out.backward(grad)
        results.append([out, features.grad, *(p.grad for p in decoder.parameters() if weight_grads)])
        decoder.zero_grad(set_to_none=True)
    for fast, modules in zip(*results):
        assert fast is not None and modules is not None
        torch.testing.assert_close(fast, modules, rtol=1e-5, atol=1e-6)
    assert float(results[0][1].abs().max()) > 0  # a gradient that reached the features
    decoder.onednn = True
    with torch.no_grad():  # the inference path (no saved inputs) gives the same values
        torch.testing.assert_close(decoder(x), results[1][0].detach(), rtol=1e-5, atol=1e-6)


def test_onednn_path_only_where_it_applies():
    """Float64 (as any other device) runs the modules: the output keeps its dtype."""
    decoder = TSDFDecoder(32).double()
    x = torch.randn(5, 32, dtype=torch.float64)
    assert decoder(x).dtype == torch.float64
    assert not onednn_mlp.usable(x) and onednn_mlp.usable(x.float()) == onednn_mlp.available()
