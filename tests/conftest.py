"""Every test process keeps NumPy to the kernels the behaviour pin was made with (entromap.determinism)."""
import entromap  # noqa: F401  (before any test module imports NumPy)
