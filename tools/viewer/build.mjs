// Bundles the page: dist/index.html and dist/viewer.js (three.js included, no network
// needed at run time). Usage: node build.mjs [OUTDIR]   (default: dist)
import { build } from 'esbuild';
import { copyFileSync, mkdirSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const out = path.resolve(process.argv[2] || path.join(here, 'dist'));
mkdirSync(out, { recursive: true });
await build({
	entryPoints: [path.join(here, 'src/main.js')],
	bundle: true,
	format: 'iife',
	minify: true,
	target: 'es2020',
	legalComments: 'eof',
	outfile: path.join(out, 'viewer.js'),
	logLevel: 'warning',
});
copyFileSync(path.join(here, 'index.html'), path.join(out, 'index.html'));
