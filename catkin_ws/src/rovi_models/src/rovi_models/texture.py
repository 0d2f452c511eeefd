"""Generated textures: the milk carton print (a texture atlas with one panel per face) and the
structured-light projector's random-dot pattern. Both are drawn with numpy/matplotlib and saved with
PIL (no timestamps in the file, so the output is byte-for-byte reproducible)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Tuple

import numpy as np
from PIL import Image


@dataclass(frozen=True)
class AtlasRect:
    """A face's rectangle in the texture atlas, in pixels (x0, y0 = top-left corner)."""
    x0: int
    y0: int
    width: int
    height: int

    def uv_rect(self, atlas_w: int, atlas_h: int) -> Tuple[float, float, float, float]:
        """(u0, v0, u1, v1) in OBJ texture coordinates (v = 0 at the bottom row of the image)."""
        return (self.x0 / atlas_w, 1.0 - (self.y0 + self.height) / atlas_h,
                (self.x0 + self.width) / atlas_w, 1.0 - self.y0 / atlas_h)


def carton_atlas(width_mm: float, body_mm: float, slope_mm: float, gable_mm: float, px_per_mm: float,
                 size_px: int = 1024, margin_px: int = 6) -> Dict[str, AtlasRect]:
    """Atlas layout of a gable-top carton: four sides in a row (+y, -x, -y, +x: the order met going
    round the carton), then the two roof slopes and the two gable ends, then the bottom."""
    w = int(np.ceil(width_mm * px_per_mm))
    side_h, slope_h, gable_h = (int(np.ceil(v * px_per_mm)) for v in (body_mm, slope_mm, gable_mm))
    step = w + margin_px
    rects = {f"side{face}": AtlasRect(i * step, 0, w, side_h) for i, face in enumerate(("+y", "-x", "-y", "+x"))}
    y1 = side_h + margin_px
    rects["slope+x"] = AtlasRect(0, y1, w, slope_h)
    rects["slope-x"] = AtlasRect(step, y1, w, slope_h)
    rects["gable+y"] = AtlasRect(2 * step, y1, w, gable_h)
    rects["gable-y"] = AtlasRect(3 * step, y1, w, gable_h)
    rects["bottom"] = AtlasRect(0, y1 + slope_h + margin_px, w, w)
    bottom = max(r.y0 + r.height for r in rects.values())
    right = max(r.x0 + r.width for r in rects.values())
    if bottom > size_px or right > size_px:
        raise ValueError(f"carton_atlas: layout {right} x {bottom} px does not fit {size_px} px")
    return rects


# Print colours (RGB in [0, 1]); named so tests can look for them in renders.
PRINT_COLOURS = {
    "front_blue": (0.08, 0.25, 0.75),
    "logo_red": (0.85, 0.10, 0.10),
    "side_green": (0.10, 0.60, 0.25),
    "back_yellow": (0.98, 0.85, 0.15),
    "side_red": (0.80, 0.15, 0.20),
    "roof_blue": (0.10, 0.15, 0.45),
    "roof_orange": (0.95, 0.50, 0.10),
    "white": (1.0, 1.0, 1.0),
}


def draw_carton_print(rects: Dict[str, AtlasRect], px_per_mm: float, size_px: int, seed: int) -> np.ndarray:
    """Draw the milk carton print into an (H, W, 3) uint8 atlas. Every face looks different (colours,
    a logo, text, a barcode), so image template matching has features and the print breaks the
    carton's 180° geometric symmetry."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Polygon, Rectangle

    c = PRINT_COLOURS
    rng = np.random.default_rng(seed)
    fig = Figure(figsize=(size_px / 72.0, size_px / 72.0), dpi=72)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, size_px)
    ax.set_ylim(size_px, 0)
    ax.axis("off")
    ax.add_patch(Rectangle((0, 0), size_px, size_px, color=(0.5, 0.5, 0.5)))

    def face(name):
        r = rects[name]
        k = px_per_mm

        def to_px(x_mm, y_mm):  # face coordinates: x right, y up, from the bottom-left corner [mm]
            return r.x0 + x_mm * k, r.y0 + r.height - y_mm * k
        return r, to_px

    def rect(name, x, y, w, h, colour):
        r, to_px = face(name)
        px, py = to_px(x, y + h)
        ax.add_patch(Rectangle((px, py), w * px_per_mm, h * px_per_mm, color=colour, lw=0))

    def text(name, x, y, s, size_mm, colour, rotation=0.0, weight="bold"):
        _, to_px = face(name)
        ax.text(*to_px(x, y), s, fontsize=size_mm * px_per_mm, color=colour, rotation=rotation,
                ha="center", va="center", weight=weight, family="DejaVu Sans")

    def circle(name, x, y, radius, colour):
        _, to_px = face(name)
        ax.add_patch(Circle(to_px(x, y), radius * px_per_mm, color=colour, lw=0))

    width = rects["side+y"].width / px_per_mm
    height = rects["side+y"].height / px_per_mm
    # Front (+y): white with a blue lower band and a wave, a red logo, the brand and the volume.
    rect("side+y", 0, 0, width, height, c["white"])
    rect("side+y", 0, 0, width, 0.38 * height, c["front_blue"])
    _, to_px = face("side+y")
    xs = np.linspace(0, width, 60)
    wave = [to_px(x, 0.38 * height + 4 * np.sin(x / width * 2 * np.pi)) for x in xs]
    ax.add_patch(Polygon(wave + [to_px(width, 0.30 * height), to_px(0, 0.30 * height)], color=c["front_blue"], lw=0))
    circle("side+y", width / 2, 0.74 * height, 20, c["logo_red"])
    circle("side+y", width / 2, 0.74 * height, 15, c["white"])
    text("side+y", width / 2, 0.74 * height, "R", 20, c["logo_red"])
    text("side+y", width / 2, 0.52 * height, "ROVI", 14, c["front_blue"])
    text("side+y", width / 2, 0.22 * height, "MILK", 13, c["white"])
    text("side+y", width / 2, 0.08 * height, "1 L  3.5 %", 6, c["white"])
    # Side (-x): green with vertical text and white stars.
    rect("side-x", 0, 0, width, height, c["side_green"])
    text("side-x", width / 2, 0.55 * height, "FRESH FARM MILK", 9, c["white"], rotation=90)
    for y in np.linspace(0.1, 0.9, 5) * height:
        circle("side-x", 0.15 * width, y, 3, c["white"])
        circle("side-x", 0.85 * width, y + 8, 3, c["back_yellow"])
    # Back (-y): yellow with a nutrition table and a barcode.
    rect("side-y", 0, 0, width, height, c["back_yellow"])
    text("side-y", width / 2, 0.9 * height, "NUTRITION", 7, (0, 0, 0))
    for i, row in enumerate(("energy 272 kJ", "fat 3.5 g", "carbohydrate 4.7 g", "protein 3.4 g", "salt 0.1 g")):
        y = 0.8 * height - i * 9
        rect("side-y", 5, y - 4.5, width - 10, 0.4, (0, 0, 0))
        text("side-y", width / 2, y, row, 4.2, (0.1, 0.1, 0.1), weight="normal")
    rect("side-y", 8, 10, width - 16, 30, c["white"])
    x = 11.0
    while x < width - 12:
        bar = rng.choice([0.4, 0.8, 1.2])
        rect("side-y", x, 14, bar, 22, (0, 0, 0))
        x += bar + rng.choice([0.4, 0.8, 1.2])
    # Side (+x): red with white checks and rotated text.
    rect("side+x", 0, 0, width, height, c["side_red"])
    for i in range(6):
        for j in range(3):
            if (i + j) % 2 == 0:
                rect("side+x", 4 + j * 22, 8 + i * 12, 12, 8, c["white"])
    text("side+x", width / 2, 0.75 * height, "ORGANIC", 11, c["white"], rotation=-90)
    # Roof slopes: dark blue with an arrow and text (+x), orange with the brand (-x).
    sh, sw = rects["slope+x"].height / px_per_mm, width
    rect("slope+x", 0, 0, sw, sh, c["roof_blue"])
    _, to_px = face("slope+x")
    ax.add_patch(Polygon([to_px(8, sh / 2 - 6), to_px(22, sh / 2 - 6), to_px(22, sh / 2 - 12), to_px(34, sh / 2),
                          to_px(22, sh / 2 + 12), to_px(22, sh / 2 + 6), to_px(8, sh / 2 + 6)], color=c["white"], lw=0))
    text("slope+x", 52, sh / 2, "OPEN", 8, c["white"])
    rect("slope-x", 0, 0, sw, sh, c["roof_orange"])
    circle("slope-x", 14, sh / 2, 9, c["logo_red"])
    text("slope-x", 45, sh / 2, "ROVI", 10, c["roof_blue"])
    # Gable ends and bottom.
    gh = rects["gable+y"].height / px_per_mm
    rect("gable+y", 0, 0, width, gh, c["white"])
    circle("gable+y", width / 2, gh * 0.35, 6, c["front_blue"])
    rect("gable-y", 0, 0, width, gh, (0.7, 0.7, 0.7))
    text("gable-y", width / 2, gh * 0.3, "2025-12", 4, (0, 0, 0))
    rect("bottom", 0, 0, width, width, (0.85, 0.85, 0.85))
    text("bottom", width / 2, width / 2, "BEST BEFORE", 5, (0, 0, 0))

    canvas.draw()
    image = np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
    return image


def random_dot_pattern(width_px: int, height_px: int, dot_px: int, density: float, seed: int,
                       rgb=(255, 0, 0)) -> np.ndarray:
    """A random-dot structured-light pattern: dot_px x dot_px dots of colour rgb on black."""
    rng = np.random.default_rng(seed)
    cells = rng.random((height_px // dot_px, width_px // dot_px)) < density
    mask = np.kron(cells, np.ones((dot_px, dot_px), dtype=bool))
    image = np.zeros((height_px, width_px, 3), dtype=np.uint8)
    image[mask] = rgb
    return image


def save_png(path, image: np.ndarray) -> None:
    Image.fromarray(np.ascontiguousarray(image, dtype=np.uint8)).save(path, format="PNG")
