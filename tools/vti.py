"""Reader for the VTK XML image data (.vti) files bridgelb writes: inline binary, LZ4 (since
2026-12-25) or zlib compressed, UInt32 or UInt64 headers. numpy and Debian's python3-lz4, so the
plotting tools need no VTK Python module. Cell data come back as arrays shaped
(nz, ny, nx[, components])."""
import base64
import re
import struct
import xml.etree.ElementTree as ET
import zlib

import lz4.block
import numpy as np

_DTYPES = {"Float64": "<f8", "Float32": "<f4", "UInt8": "u1", "Int32": "<i4", "Int64": "<i8", "UInt32": "<u4"}


def _decompress(block, compressor, size):
    if compressor == "vtkZLibDataCompressor":
        return zlib.decompress(block)
    if compressor == "vtkLZ4DataCompressor":  # raw LZ4 blocks, no frame
        return lz4.block.decompress(block, uncompressed_size=size)
    raise ValueError(f"unsupported VTK compressor '{compressor}' (zlib and LZ4 are read)")


def _decode(text, header_type, compressor):
    """Bytes of one inline binary DataArray; compressor: the file's attribute, or None."""
    text = "".join(text.split())
    hsize = 8 if header_type == "UInt64" else 4
    hfmt = "<Q" if hsize == 8 else "<I"
    if compressor is None:
        raw = base64.b64decode(text)
        n = struct.unpack(hfmt, raw[:hsize])[0]
        return raw[hsize:hsize + n]
    # The header (block count, block size, last block size, compressed sizes) is base64-encoded
    # on its own, then the compressed blocks.
    first = base64.b64decode(text[:16])  # 12 bytes: enough for the block count
    nblocks = struct.unpack(hfmt, first[:hsize])[0]
    hlen = (3 + nblocks) * hsize
    hb64 = 4 * ((hlen + 2) // 3)
    header = base64.b64decode(text[:hb64])
    sizes = struct.unpack("<" + ("Q" if hsize == 8 else "I") * (3 + nblocks), header[:hlen])
    block, last = sizes[1], sizes[2] or sizes[1]
    data = base64.b64decode(text[hb64:])
    out, pos = [], 0
    for k, c in enumerate(sizes[3:]):
        out.append(_decompress(data[pos:pos + c], compressor, last if k == nblocks - 1 else block))
        pos += c
    return b"".join(out)


def read_vti(path):
    root = ET.parse(path).getroot()
    header_type = root.get("header_type", "UInt32")
    compressor = root.get("compressor")
    img = root.find("ImageData")
    ext = [int(v) for v in img.get("WholeExtent").split()]
    nx, ny, nz = ext[1] - ext[0], ext[3] - ext[2], ext[5] - ext[4]
    origin = np.array([float(v) for v in img.get("Origin").split()])
    spacing = float(img.get("Spacing").split()[0])
    fields, meta = {}, {}
    for arr in root.iter("Array"):
        if arr.get("type") == "String":
            raw = _decode(arr.text or "", header_type, compressor)
            meta[arr.get("Name")] = raw.rstrip(b"\0").decode("utf-8", "replace")
    for da in img.iter("DataArray"):
        raw = _decode(da.text or "", header_type, compressor)
        a = np.frombuffer(raw, dtype=_DTYPES[da.get("type")])
        nc = int(da.get("NumberOfComponents", "1"))
        shape = (nz, ny, nx, nc) if nc > 1 else (nz, ny, nx)
        fields[da.get("Name")] = a.reshape(shape)
    return {"nx": nx, "ny": ny, "nz": nz, "origin": origin, "spacing": spacing, "fields": fields, "meta": meta}


def read_pvd(path):
    """[(time, file)] of a .pvd series, part 0 (the fluid) only."""
    root = ET.parse(path).getroot()
    out = []
    for ds in root.iter("DataSet"):
        if ds.get("part", "0") == "0":
            out.append((float(ds.get("timestep")), ds.get("file")))
    return out
