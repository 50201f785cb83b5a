"""Float RGB OpenEXR in and out of numpy, for scripts that run inside Blender.

    read_rgb(path)          -> float32 array H x W x 3, row 0 at the top
    write_rgb(path, array)  float32 H x W x 3 (row 0 at the top) -> PATH

read_rgb loads through bpy (whatever Blender's compositor wrote: any
compression, half or float) as non-colour data, so no colour transform
touches the values. write_rgb does not go through Blender at all: it encodes
a scanline EXR (FLOAT B, G, R channels, ZIP compression, 16 lines a block)
with numpy and zlib, because Blender's own image saving applies the scene's
colour management to some formats and keeps alpha we do not want; here the
bytes are exactly the array's. The file is written under a temporary name in
the same folder (`.tmp-HOST-PID-write.exr`) and renamed into place, so a killed
process never leaves a partial PATH.

Both take and give row 0 at the TOP (image order, as every sunlapse reader
expects); Blender's pixel buffers start at the bottom row, read_rgb flips.
"""

import os
import struct
import zlib

import numpy

import temporaries  # the scripts' folder is on sys.path wherever this is imported

# EXR constants (OpenEXR file layout, "Technical Introduction").
_MAGIC = 20000630
_PIXEL_TYPE_FLOAT = 2
_COMPRESSION_ZIP = 3  # zlib over 16 scanlines
_LINES_PER_ZIP_BLOCK = 16


def temporary_path(path):
    """The temporary write_rgb writes before renaming to path: this process's,
    in path's folder, so a rename is atomic and a crash leaves only a
    recognisable `.tmp-HOST-PID-write.exr` (temporaries.py)."""
    return os.path.join(os.path.dirname(os.path.abspath(path)), f".tmp-{temporaries.owner()}-write.exr")


def read_rgb(path):
    """The RGB channels of the EXR at path as float32 H x W x 3, row 0 at the top."""
    import bpy  # only inside Blender; write_rgb works anywhere

    image = bpy.data.images.load(path, check_existing=False)
    try:
        # Non-colour: the buffer is the file's values, whatever the scene's
        # colour management says.
        image.colorspace_settings.is_data = True
        width, height = image.size
        if width <= 0 or height <= 0:
            raise ValueError(f"{path}: Blender could not load it as an image")
        pixels = numpy.empty(width * height * 4, dtype=numpy.float32)
        image.pixels.foreach_get(pixels)
    finally:
        bpy.data.images.remove(image)
    rgba = pixels.reshape(height, width, 4)
    return numpy.ascontiguousarray(rgba[::-1, :, :3])


def _attribute(name, kind, value):
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value


def _header(width, height):
    channels = b""
    for name in (b"B", b"G", b"R"):  # EXR lists channels alphabetically
        channels += name + b"\0" + struct.pack("<iB3xii", _PIXEL_TYPE_FLOAT, 0, 1, 1)
    channels += b"\0"
    window = struct.pack("<iiii", 0, 0, width - 1, height - 1)  # inclusive bounds
    return (struct.pack("<ii", _MAGIC, 2)  # version 2, single-part scanline
            + _attribute("channels", "chlist", channels)
            + _attribute("compression", "compression", bytes([_COMPRESSION_ZIP]))
            + _attribute("dataWindow", "box2i", window)
            + _attribute("displayWindow", "box2i", window)
            + _attribute("lineOrder", "lineOrder", bytes([0]))  # increasing y
            + _attribute("pixelAspectRatio", "float", struct.pack("<f", 1.0))
            + _attribute("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0))
            + _attribute("screenWindowWidth", "float", struct.pack("<f", 1.0))
            + b"\0")


def _zip_block(raw):
    """OpenEXR's ZIP: bytes split into even and odd halves, then a byte delta
    predictor, then zlib. A block that would not shrink is stored raw (the
    reader knows it by its size)."""
    data = numpy.frombuffer(raw, dtype=numpy.uint8)
    split = numpy.concatenate((data[0::2], data[1::2]))
    predicted = split.copy()
    predicted[1:] = (split[1:].astype(numpy.int16) - split[:-1].astype(numpy.int16) + 128) & 0xFF
    packed = zlib.compress(predicted.tobytes(), 6)
    return packed if len(packed) < len(raw) else raw


def encode_rgb(array):
    """The bytes of a float RGB EXR holding array (H x W x 3, row 0 at the top)."""
    pixels = numpy.asarray(array, dtype=numpy.float32)
    if pixels.ndim != 3 or pixels.shape[2] != 3 or pixels.shape[0] < 1 or pixels.shape[1] < 1:
        raise ValueError(f"write_rgb: expected an H x W x 3 array, got shape {pixels.shape}")
    height, width = pixels.shape[:2]
    # Per scanline: all of B, then all of G, then all of R, little-endian float32.
    planar = numpy.ascontiguousarray(pixels[:, :, ::-1].transpose(0, 2, 1), dtype="<f4")
    header = _header(width, height)
    blocks = []
    for y in range(0, height, _LINES_PER_ZIP_BLOCK):
        data = _zip_block(planar[y:y + _LINES_PER_ZIP_BLOCK].tobytes())
        blocks.append(struct.pack("<ii", y, len(data)) + data)
    offsets = []
    position = len(header) + 8 * len(blocks)
    for block in blocks:
        offsets.append(position)
        position += len(block)
    return header + struct.pack(f"<{len(offsets)}Q", *offsets) + b"".join(blocks)


def write_through(temporary, path, write):
    """Calls write(temporary), then renames temporary to path (atomic in one
    folder), so a reader never sees a partial path; on any failure the
    temporary is removed and the error goes on. Returns what write returned."""
    try:
        result = write(temporary)
        os.replace(temporary, path)
        return result
    except BaseException:
        try:
            os.remove(temporary)
        except OSError:
            pass
        raise


def write_rgb(path, array):
    """Writes array (float H x W x 3, row 0 at the top) to path as a float
    RGB EXR, through a temporary in the same folder and a rename."""
    data = encode_rgb(array)

    def write(temporary):
        with open(temporary, "wb") as f:
            f.write(data)

    write_through(temporary_path(path), path, write)
