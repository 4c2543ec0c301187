// Bundles the viewer: src/main.js (with three.js from node_modules) into OUTDIR/viewer.js, and
// copies the page and its stylesheet. Nothing is fetched at run time from outside the server.
//
//   node build.mjs --outdir DIR [--dev]     (--dev: no minification, inline source map)
import { build } from 'esbuild';
import { copyFileSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
let outdir = join(here, 'dist');
let dev = false;
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--outdir' && i + 1 < args.length) outdir = resolve(args[++i]);
  else if (args[i] === '--dev') dev = true;
  else {
    console.error(`build.mjs: unknown argument ${args[i]} (usage: node build.mjs --outdir DIR [--dev])`);
    process.exit(2);
  }
}

mkdirSync(outdir, { recursive: true });
await build({
  entryPoints: [join(here, 'src', 'main.js')],
  outfile: join(outdir, 'viewer.js'),
  bundle: true,
  format: 'iife',
  target: ['es2020'],
  minify: !dev,
  sourcemap: dev ? 'inline' : false,
  legalComments: 'eof',
  logLevel: 'warning',
});
for (const f of ['index.html', 'viewer.css']) copyFileSync(join(here, 'src', f), join(outdir, f));
console.log(`orate viewer: built ${outdir}`);
