// Bundles the page: dist/index.html and dist/viewer.js (three.js included, no network
// needed at run time). Usage: node build.mjs [OUTDIR]   (default: dist)
import { createRequire } from 'node:module';
import { copyFileSync, mkdirSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
// esbuild from the build tree's node_modules when given, else from ./node_modules.
const require = createRequire(process.env.MOCAPI_NODE_MODULES ? path.join(process.env.MOCAPI_NODE_MODULES, 'x.js') : import.meta.url);
const { build } = require('esbuild');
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
	// The build tree's `npm ci` (CMakeLists.txt), else ./node_modules.
	nodePaths: process.env.MOCAPI_NODE_MODULES ? [process.env.MOCAPI_NODE_MODULES] : [],
});
copyFileSync(path.join(here, 'index.html'), path.join(out, 'index.html'));
