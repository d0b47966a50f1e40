//! Reading triangle meshes from OBJ (vertices and faces; faces with more than
//! three vertices are fanned) and STL (ASCII or binary) files.

use std::path::Path;

/// A triangle soup with shared vertices: positions in m (after scaling) and
/// vertex-index triples.
#[derive(Debug, Clone, Default)]
pub struct MeshData {
    /// Vertex positions.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

/// Reads an OBJ or STL file (by extension). The error is a message for the
/// file's field.
pub fn read_mesh(path: &Path) -> Result<MeshData, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read mesh {}: {e}", path.display()))?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let mesh = match ext.as_str() {
        "obj" => parse_obj(&String::from_utf8_lossy(&bytes))?,
        "stl" => parse_stl(&bytes)?,
        _ => return Err(format!("unknown mesh extension {ext:?} of {}: use .obj or .stl", path.display())),
    };
    if mesh.triangles.is_empty() {
        return Err(format!("mesh {} has no triangles", path.display()));
    }
    if mesh.vertices.iter().flatten().any(|v| !v.is_finite()) {
        return Err(format!("mesh {} has a non-finite vertex", path.display()));
    }
    Ok(mesh)
}

/// Parses OBJ text: `v x y z` and `f a b c ...` (1-based or negative indices,
/// `a/t/n` forms accepted).
pub fn parse_obj(text: &str) -> Result<MeshData, String> {
    let mut m = MeshData::default();
    for (ln, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let v: Vec<f64> = it
                    .take(3)
                    .map(|t| t.parse().map_err(|_| format!("line {}: bad vertex {t:?}", ln + 1)))
                    .collect::<Result<_, _>>()?;
                if v.len() != 3 {
                    return Err(format!("line {}: a vertex needs three coordinates", ln + 1));
                }
                m.vertices.push([v[0], v[1], v[2]]);
            }
            Some("f") => {
                let mut idx = Vec::new();
                for t in it {
                    let first = t.split('/').next().unwrap_or("");
                    let i: i64 = first.parse().map_err(|_| format!("line {}: bad face index {t:?}", ln + 1))?;
                    let n = m.vertices.len() as i64;
                    let k = if i < 0 { n + i } else { i - 1 };
                    if k < 0 || k >= n {
                        return Err(format!("line {}: face index {i} out of range ({n} vertices so far)", ln + 1));
                    }
                    idx.push(k as u32);
                }
                if idx.len() < 3 {
                    return Err(format!("line {}: a face needs at least three vertices", ln + 1));
                }
                for k in 1..idx.len() - 1 {
                    m.triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(m)
}

/// Parses an STL file, ASCII (`solid ... facet ... vertex x y z`) or binary.
pub fn parse_stl(bytes: &[u8]) -> Result<MeshData, String> {
    let is_ascii = bytes.starts_with(b"solid") && std::str::from_utf8(bytes).is_ok_and(|s| s.contains("facet"));
    let mut soup: Vec<[f64; 3]> = Vec::new();
    if is_ascii {
        let text = std::str::from_utf8(bytes).unwrap_or("");
        for line in text.lines() {
            let mut it = line.split_whitespace();
            if it.next() == Some("vertex") {
                let v: Vec<f64> = it
                    .take(3)
                    .map(|t| t.parse().map_err(|_| format!("bad STL vertex {t:?}")))
                    .collect::<Result<_, _>>()?;
                if v.len() != 3 {
                    return Err("an STL vertex needs three coordinates".into());
                }
                soup.push([v[0], v[1], v[2]]);
            }
        }
    } else {
        if bytes.len() < 84 {
            return Err("binary STL shorter than its 84-byte header".into());
        }
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if bytes.len() < 84 + 50 * n {
            return Err(format!("binary STL announces {n} triangles but is {} bytes long", bytes.len()));
        }
        for t in 0..n {
            let base = 84 + 50 * t + 12;
            for v in 0..3 {
                let mut p = [0.0; 3];
                for (c, pc) in p.iter_mut().enumerate() {
                    let o = base + 12 * v + 4 * c;
                    *pc = f64::from(f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]));
                }
                soup.push(p);
            }
        }
    }
    if !soup.len().is_multiple_of(3) {
        return Err("STL vertices do not form whole triangles".into());
    }
    // Weld identical vertices so the mesh is connected.
    let mut m = MeshData::default();
    let mut index: std::collections::HashMap<[u64; 3], u32> = std::collections::HashMap::new();
    let mut ids = Vec::with_capacity(soup.len());
    for p in soup {
        let key = [p[0].to_bits(), p[1].to_bits(), p[2].to_bits()];
        let id = *index.entry(key).or_insert_with(|| {
            m.vertices.push(p);
            (m.vertices.len() - 1) as u32
        });
        ids.push(id);
    }
    m.triangles = ids.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obj_quads_are_fanned_and_stl_ascii_is_welded() {
        let m = parse_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\nendfacet\n\
                   facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let m = parse_stl(stl.as_bytes()).unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.triangles.len(), 2);
        assert!(parse_obj("v 0 0 0\nf 1 2 3\n").is_err());
    }
}
