// xatlas (the npm package xatlasjs: xatlas compiled to WebAssembly) on the
// OBJ files bench/export_val_obj.py writes: charts, parameterises and packs
// each part with xatlas's default options and writes OUT/NNNNN.xatlas.obj
// (the input's v list, vt in [0,1]² with the aspect kept: xatlasjs returns
// u / width and v / height; they are scaled by width / max(width, height)
// and height / max(width, height), f v/vt) for `seamgen eval`, and one
// JSON line per part on stdout: n, triangles, ms (AddMesh + Generate, wall
// clock, after one warm-up part), utilisation (UV area / [0,1]² area), atlas
// width and height in texels.
//
//   node bench/vs_xatlas.mjs IN_DIR OUT_DIR [--limit N]
//
// xatlasjs is looked up in bench/node_modules (bench/vs_xatlas.sh installs it).
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const pkg = path.join(here, "node_modules", "xatlasjs", "dist", "node");
const { Api } = await import(path.join(pkg, "api.mjs"));
const createXAtlasModule = (await import(path.join(pkg, "xatlas.js"))).default;

const args = process.argv.slice(2);
if (args.length < 2) {
  console.error("usage: node bench/vs_xatlas.mjs IN_DIR OUT_DIR [--limit N]");
  process.exit(2);
}
const [inDir, outDir] = args;
const li = args.indexOf("--limit");
const limit = li >= 0 ? parseInt(args[li + 1], 10) : 0;
fs.mkdirSync(outDir, { recursive: true });

const XatlasApi = Api(createXAtlasModule);
const api = await new Promise((resolve) => {
  const a = new XatlasApi(() => resolve(a), (file) => path.join(pkg, file));
});

function readObj(file) {
  const v = [], f = [];
  for (const line of fs.readFileSync(file, "utf8").split("\n")) {
    const s = line.trim().split(/\s+/);
    if (s[0] === "v") v.push(+s[1], +s[2], +s[3]);
    else if (s[0] === "f") {
      const ids = s.slice(1).map((t) => parseInt(t, 10) - 1);
      for (let k = 1; k + 1 < ids.length; ++k) f.push(ids[0], ids[k], ids[k + 1]);
    }
  }
  return { v: new Float32Array(v), f: new Uint16Array(f) };
}

function unwrap(mesh) {
  api.createAtlas();
  const t0 = process.hrtime.bigint();
  api.addMesh(mesh.f, mesh.v);
  const atlas = api.generateAtlas({}, {}, true);
  const ms = Number(process.hrtime.bigint() - t0) / 1e6;
  api.destroyAtlas();
  return { atlas, ms };
}

const files = fs.readdirSync(inDir).filter((n) => /^\d+\.obj$/.test(n)).sort();
let done = 0;
for (const name of files) {
  if (limit && done >= limit) break;
  const mesh = readObj(path.join(inDir, name));
  if (done === 0) unwrap(mesh);  // warm-up (WebAssembly compilation)
  let r;
  try {
    r = unwrap(mesh);
  } catch (e) {
    console.log(JSON.stringify({ n: parseInt(name, 10), error: String(e) }));
    ++done;
    continue;
  }
  const { atlas, ms } = r;
  const m = atlas.meshes[0];
  const side = Math.max(atlas.width, atlas.height) || 1;
  const sx = atlas.width / side, sy = atlas.height / side;
  const uv = new Float64Array(m.vertexCount * 2);
  for (let i = 0; i < m.vertexCount; ++i) {
    uv[2 * i] = m.vertex.coords1[2 * i] * sx;
    uv[2 * i + 1] = m.vertex.coords1[2 * i + 1] * sy;
  }
  let out = `# xatlas (xatlasjs) UVs in a ${atlas.width} x ${atlas.height} atlas, aspect kept\n`;
  for (let i = 0; i < mesh.v.length; i += 3) out += `v ${mesh.v[i]} ${mesh.v[i + 1]} ${mesh.v[i + 2]}\n`;
  for (let i = 0; i < m.vertexCount; ++i) out += `vt ${uv[2 * i]} ${uv[2 * i + 1]}\n`;
  let area = 0;
  for (let t = 0; t < m.index.length; t += 3) {
    const a = m.index[t], b = m.index[t + 1], c = m.index[t + 2];
    out += `f ${m.oldIndexes[a] + 1}/${a + 1} ${m.oldIndexes[b] + 1}/${b + 1} ${m.oldIndexes[c] + 1}/${c + 1}\n`;
    const ux = uv[2 * b] - uv[2 * a], uy = uv[2 * b + 1] - uv[2 * a + 1];
    const wx = uv[2 * c] - uv[2 * a], wy = uv[2 * c + 1] - uv[2 * a + 1];
    area += 0.5 * Math.abs(ux * wy - uy * wx);
  }
  fs.writeFileSync(path.join(outDir, name.replace(".obj", ".xatlas.obj")), out);
  console.log(JSON.stringify({
    n: parseInt(name, 10), triangles: mesh.f.length / 3, ms, utilisation: area,
    width: atlas.width, height: atlas.height,
  }));
  ++done;
}
