"""sparsemorph: blend shapes (morph targets) evaluated on the GPU from sparse deltas.

    import sparsemorph
    device = sparsemorph.Device()                  # lavapipe, or a GPU by name or index
    head = sparsemorph.load("assets/head/head.glb")
    renderer = sparsemorph.Renderer(device, width=256, height=256)
    image = renderer.render(head, {"jawOpen": 1.0}).image  # uint8 (H, W, 4), morphrender's bytes
    batch = renderer.render_batch(head, [{"jawOpen": 1.0}, {}], depth=True)  # .image (B, H, W, 4), .depth
    assert sparsemorph.compare(image, batch.image[0])  # a Comparison, truthy when it passed
    positions, normals = head.pose({"jawOpen": 1.0}, device=device)[0]

Bad input raises ValueError with the library's message (naming the file, target or field), a
missing file FileNotFoundError, a device failure RuntimeError. Objects share nothing global: one
Device and Renderer per thread or process; `with Device() as d, Renderer(d) as r:` releases the
GPU objects at the block's end. `write_png` / `read_png` write and read the 8-bit PNGs the tools
write.
"""
from ._sparsemorph import (DEFAULT_CAMERA, METHODS, Asset, Comparison, Device, Rendered, Renderer, __version__, compare,
                           difference, load, write_compare_report)
from .conventions import ARKIT_NAMES, MEDIAPIPE_NAMES, read_audio2face_csv, weights_from
from .png import read_png, write_png

__all__ = ["DEFAULT_CAMERA", "METHODS", "__version__", "Asset", "Comparison", "Device", "Rendered", "Renderer", "compare",
           "difference", "load", "write_compare_report", "weights_from", "read_audio2face_csv", "ARKIT_NAMES", "MEDIAPIPE_NAMES", "read_png", "write_png"]
