#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""PCD helpers for bench/pcl_tool_normals.sh and bench/point_order.sh.

    /usr/bin/python3 bench/pcd_tools.py xyz IN.pcd OUT.pcd      x y z of IN to OUT; prints
                                                                 "points N spacing S" (median
                                                                 nearest-neighbour distance)
    /usr/bin/python3 bench/pcd_tools.py info IN.pcd             points, fields, finite normals
    /usr/bin/python3 bench/pcd_tools.py split IN.pcd STEM [SEED] STEM_n.pcd (x y z normals),
                                                                 STEM_xyz.pcd (x y z), and each
                                                                 shuffled: STEM_n_shuf.pcd,
                                                                 STEM_xyz_shuf.pcd (seed 1)
    /usr/bin/python3 bench/pcd_tools.py compare A.pcd B.pcd [GA.pcd GB.pcd]
                                                                 two labelled clouds matched by
                                                                 position: "points N differing D
                                                                 guards yes|no|-"
    /usr/bin/python3 bench/pcd_tools.py normals-table DIR MODEL...
                                                                 the Markdown table of
                                                                 pcl_tool_normals.sh from DIR

Reads PCD files written ascii, binary or binary_compressed (LZF); writes binary. Uses
Debian's python3-numpy, and python3-open3d for the spacing (KDTreeFlann), so run it with
/usr/bin/python3."""
import json
import os
import struct
import sys

import numpy as np

_TYPES = {('F', 4): '<f4', ('F', 8): '<f8', ('U', 1): 'u1', ('U', 2): '<u2', ('U', 4): '<u4',
          ('U', 8): '<u8', ('I', 1): 'i1', ('I', 2): '<i2', ('I', 4): '<i4', ('I', 8): '<i8'}


def lzf_decompress(src, usize):
    """liblzf's decompressor, as PCL's binary_compressed uses it."""
    out = bytearray(usize)
    i = o = 0
    n = len(src)
    while i < n:
        c = src[i]
        i += 1
        if c < 32:  # a literal run of c + 1 bytes
            ln = c + 1
            out[o:o + ln] = src[i:i + ln]
            i += ln
            o += ln
        else:  # a back reference
            ln = c >> 5
            if ln == 7:
                ln += src[i]
                i += 1
            ref = o - ((c & 0x1f) << 8) - src[i] - 1
            i += 1
            ln += 2
            if ref < 0:
                raise ValueError('LZF: reference before the start')
            if ref + ln <= o:  # no overlap: one slice
                out[o:o + ln] = out[ref:ref + ln]
                o += ln
            else:  # overlapping: byte by byte, each copy may read the one before
                for k in range(ln):
                    out[o] = out[ref + k]
                    o += 1
    if o != usize:
        raise ValueError('LZF: %d bytes decoded, %d expected' % (o, usize))
    return bytes(out)


def read_pcd(path):
    """(header dict, numpy structured array with one field per PCD field)."""
    with open(path, 'rb') as f:
        hdr = {}
        while True:
            line = f.readline()
            if not line:
                raise ValueError('%s: no DATA line' % path)
            s = line.decode('ascii', 'replace').strip()
            if not s or s.startswith('#'):
                continue
            k, *v = s.split()
            hdr[k.upper()] = v
            if k.upper() == 'DATA':
                break
        body = f.read()
    fields = hdr['FIELDS']
    sizes = [int(x) for x in hdr['SIZE']]
    types = hdr['TYPE']
    counts = [int(x) for x in hdr.get('COUNT', ['1'] * len(fields))]
    n = int(hdr['POINTS'][0])
    data = hdr['DATA'][0].lower()
    dt = []
    for i, (name, size, typ, count) in enumerate(zip(fields, sizes, types, counts)):
        name = name if name != '_' else '_pad%d' % i
        dt.append((name, _TYPES[(typ, size)], (count,)) if count > 1 else (name, _TYPES[(typ, size)]))
    dt = np.dtype(dt)
    if data == 'binary':
        arr = np.frombuffer(body, dtype=dt, count=n).copy()
    elif data == 'ascii':
        vals = np.array(body.split(), dtype=np.float64).reshape(n, -1)
        arr = np.zeros(n, dtype=dt)
        col = 0
        for name in dt.names:
            c = dt[name].shape[0] if dt[name].shape else 1
            arr[name] = vals[:, col] if c == 1 else vals[:, col:col + c]
            col += c
    elif data == 'binary_compressed':
        csize, usize = struct.unpack('<II', body[:8])
        raw = lzf_decompress(body[8:8 + csize], usize)
        arr = np.zeros(n, dtype=dt)
        off = 0
        for name in dt.names:  # the fields one after another
            sub = dt[name]
            nb = sub.itemsize * n
            arr[name] = np.frombuffer(raw[off:off + nb], dtype=sub.base).reshape((n,) + sub.shape)
            off += nb
    else:
        raise ValueError('%s: unsupported DATA %s' % (path, data))
    return hdr, arr


def write_pcd(path, columns):
    """A binary PCD of float32 fields: columns is a list of (name, 1-D array)."""
    n = len(columns[0][1])
    arr = np.stack([np.asarray(c, dtype='<f4') for _, c in columns], axis=1)
    k = len(columns)
    hdr = ('# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS %s\nSIZE %s\n'
           'TYPE %s\nCOUNT %s\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\n'
           'DATA binary\n' % (' '.join(name for name, _ in columns), ' '.join(['4'] * k),
                              ' '.join(['F'] * k), ' '.join(['1'] * k), n, n))
    with open(path, 'wb') as f:
        f.write(hdr.encode('ascii'))
        f.write(np.ascontiguousarray(arr).tobytes())


def xyz_of(arr):
    return np.stack([arr['x'], arr['y'], arr['z']], axis=1).astype(np.float64)


def normals_of(arr):
    return np.stack([arr['normal_x'], arr['normal_y'], arr['normal_z']], axis=1).astype(np.float64)


def write_xyz(path, xyz):
    write_pcd(path, [('x', xyz[:, 0]), ('y', xyz[:, 1]), ('z', xyz[:, 2])])


def median_spacing(xyz):
    """Median distance from each point to its nearest other point (Open3D KDTreeFlann, 2-NN)."""
    import open3d as o3d
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(xyz))
    tree = o3d.geometry.KDTreeFlann(pc)
    d = np.full(len(xyz), np.nan)
    for i in range(len(xyz)):
        k, _, d2 = tree.search_knn_vector_3d(xyz[i], 2)
        if k > 1:
            d[i] = np.sqrt(d2[1])
    return float(np.nanmedian(d))


def by_position(arr):
    """The array sorted by x, then y, then z (as stored)."""
    return arr[np.lexsort((arr['z'], arr['y'], arr['x']))]


def compare(a_path, b_path, ga_path=None, gb_path=None):
    """Two labelled clouds of the same points in any order: (points, labels that differ,
    guards: 'yes', 'yes (max difference d)', 'no (...)' or '-' without guard files)."""
    a = by_position(read_pcd(a_path)[1])
    b = by_position(read_pcd(b_path)[1])
    if len(a) != len(b):
        raise ValueError('%s has %d points, %s %d' % (a_path, len(a), b_path, len(b)))
    for c in 'xyz':
        if not np.array_equal(a[c], b[c], equal_nan=True):
            raise ValueError('%s and %s do not hold the same positions' % (a_path, b_path))
    differ = int((a['label'] != b['label']).sum())
    guards = '-'
    if ga_path and gb_path:
        ga = xyz_of(read_pcd(ga_path)[1])
        gb = xyz_of(read_pcd(gb_path)[1])
        if len(ga) != len(gb):
            guards = 'no (%d and %d guards)' % (len(ga), len(gb))
        else:
            diff = float(np.abs(ga - gb).max()) if len(ga) else 0.0
            pts = xyz_of(a)
            pts = pts[np.all(np.isfinite(pts), axis=1)]
            scale = float(np.linalg.norm(pts.max(0) - pts.min(0))) if len(pts) else 1.0
            if diff == 0:
                guards = 'yes'
            elif diff <= 1e-6 * scale:
                guards = 'yes (max difference %.1g)' % diff
            else:
                guards = 'no (max difference %.3g)' % diff
    return len(a), differ, guards


def _json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def normals_table(folder, models):
    """pcl_tool_normals.sh's table from DIR/MODEL_mesh.json, DIR/MODEL_{ne,mls}_{def,ori}.json
    and the labelled clouds DIR/MODEL_{ne,mls}_{def,ori}.pcd."""
    rows = ['| model | normals | points | default: guards | `-normals orient`: guards | same? '
            '| default rule | sign_check: given disagreement | oriented disagreement '
            '| labels differing (default vs orient) | mesh normals: guards |',
            '|---|---|---|---|---|---|---|---|---|---|---|']
    same = total = 0
    for m in models:
        mesh = _json(os.path.join(folder, m + '_mesh.json'))
        mesh_guards = mesh['guards'] if mesh else '-'
        for src, label in (('ne', 'pcl_normal_estimation'), ('mls', 'pcl_mls_smoothing')):
            stem = os.path.join(folder, '%s_%s' % (m, src))
            d, o = _json(stem + '_def.json'), _json(stem + '_ori.json')
            if d is None or o is None:
                why = open(stem + '.why').read().strip() if os.path.exists(stem + '.why') else 'no run'
                rows.append('| %s | %s | | %s | | | | | | | %s |' % (m, label, why, mesh_guards))
                continue
            total += 1
            eq = d['guards'] == o['guards']
            same += eq
            sc = d.get('sign_check') or {}
            fig = lambda k: '%.2f%%' % (100 * sc[k]) if isinstance(sc.get(k), (int, float)) else '-'
            try:
                differ = compare(stem + '_def.pcd', stem + '_ori.pcd')[1]
            except (OSError, ValueError) as e:
                differ = 'n/a (%s)' % e
            rule = d['normals']
            if rule != 'orient' or not sc.get('mixed'):  # the figures say why only then
                rule += ' (%s)' % d['normal_rule_reason']
            rows.append('| %s | %s | %d | %d | %d | %s | %s | %s | %s | %s | %s |' % (
                m, label, d['points'], d['guards'], o['guards'], 'same' if eq else '**differ**',
                rule, fig('given_disagreement'),
                fig('oriented_disagreement'), differ, mesh_guards))
    rows.append('')
    rows.append('The default gives the guard count of `-normals orient` on %d of %d rows.' % (same, total))
    return '\n'.join(rows)


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    cmd, args = argv[1], argv[2:]
    if cmd == 'xyz' and len(args) == 2:
        xyz = xyz_of(read_pcd(args[0])[1])
        xyz = xyz[np.all(np.isfinite(xyz), axis=1)]
        write_xyz(args[1], xyz)
        print('points %d spacing %.9g' % (len(xyz), median_spacing(xyz)))
    elif cmd == 'info' and len(args) == 1:
        hdr, arr = read_pcd(args[0])
        s = 'points %d fields %s' % (len(arr), ','.join(hdr['FIELDS']))
        if 'normal_x' in arr.dtype.names:
            s += ' finite_normals %d' % int(np.all(np.isfinite(normals_of(arr)), axis=1).sum())
        print(s)
    elif cmd == 'split' and len(args) in (2, 3):
        arr = read_pcd(args[0])[1]
        p, nrm = xyz_of(arr), normals_of(arr)
        perm = np.random.default_rng(int(args[2]) if len(args) == 3 else 1).permutation(len(p))
        names = ('normal_x', 'normal_y', 'normal_z')
        for suffix, idx in (('', np.arange(len(p))), ('_shuf', perm)):
            cols = [(c, p[idx, i]) for i, c in enumerate('xyz')]
            write_pcd(args[1] + '_xyz' + suffix + '.pcd', cols)
            write_pcd(args[1] + '_n' + suffix + '.pcd',
                      cols + [(c, nrm[idx, i]) for i, c in enumerate(names)])
    elif cmd == 'compare' and len(args) in (2, 4):
        n, differ, guards = compare(*args)
        print('points %d differing %d guards %s' % (n, differ, guards))
    elif cmd == 'normals-table' and len(args) >= 2:
        print(normals_table(args[0], args[1:]))
    else:
        sys.exit(__doc__)


if __name__ == '__main__':
    main(sys.argv)
