// Starts GaitLab the way `make run` does (`gaitlab run`: embedded PostgreSQL, migrations, demo seed, worker,
// server) in a throwaway state directory on free ports, and stops it cleanly afterwards.
import { execFileSync, spawn } from "node:child_process";
import { chmodSync, mkdtempSync, rmSync } from "node:fs";
import { createServer } from "node:net";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";

const repo = resolve(import.meta.dirname, "..", "..");

function freePort() {
  return new Promise((ok, fail) => {
    const srv = createServer();
    srv.unref();
    srv.on("error", fail);
    srv.listen(0, "127.0.0.1", () => {
      const { port } = srv.address();
      srv.close(() => ok(port));
    });
  });
}

/** A simulated 4-sensor walk (the simulator's small suite, first scenario) written as a canonical CSV. */
export function simulatedCsv(path, seed) {
  const script = [
    "import sys",
    "from gaitcore.simulate import simulate, small_suite",
    "from gaitlab.importers.canonical import write_canonical_csv",
    "rec = simulate(small_suite()[0], seed=int(sys.argv[2]))",
    "data = write_canonical_csv({loc: (rec.time_s, s.acc_mps2, s.gyr_radps) for loc, s in rec.sensors.items()})",
    "open(sys.argv[1], 'wb').write(data)",
  ].join("\n");
  execFileSync(join(repo, ".venv", "bin", "python"), ["-c", script, path, String(seed)], { cwd: repo, stdio: "inherit" });
  return path;
}

export async function startApp({ timeoutMs = 120_000 } = {}) {
  const varDir = mkdtempSync(join(tmpdir(), "gaitlab-e2e-"));
  chmodSync(varDir, 0o755); // the embedded database runs as the postgres user when we are root
  const port = await freePort();
  const pgPort = await freePort();
  const env = { ...process.env, PORT: String(port), EMBEDDED_PG_PORT: String(pgPort), VAR_DIR: varDir };
  delete env.DATABASE_URL;
  const child = spawn(join(repo, ".venv", "bin", "gaitlab"), ["run"], { cwd: repo, env, stdio: ["ignore", "pipe", "pipe"] });
  let log = "";
  child.stdout.on("data", (d) => (log += d));
  child.stderr.on("data", (d) => (log += d));
  const baseUrl = `http://127.0.0.1:${port}`;
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    if (child.exitCode !== null) throw new Error(`gaitlab run exited early:\n${log}`);
    try {
      const res = await fetch(`${baseUrl}/api/health`);
      if (res.ok) break;
    } catch {
      // not up yet
    }
    if (Date.now() > deadline) throw new Error(`gaitlab run not healthy after ${timeoutMs} ms:\n${log}`);
    await new Promise((r) => setTimeout(r, 250));
  }
  const demo = /demo login: (\S+) \/ (\S+)/.exec(log);
  return {
    baseUrl,
    demoLogin: demo ? { email: demo[1], password: demo[2] } : null,
    log: () => log,
    async stop() {
      if (child.exitCode === null) {
        const exited = new Promise((r) => child.once("exit", r));
        child.kill("SIGINT"); // Ctrl-C: the runner stops the worker and the embedded database itself
        await Promise.race([exited, new Promise((r) => setTimeout(r, 30_000))]);
        if (child.exitCode === null) child.kill("SIGKILL");
      }
      rmSync(varDir, { recursive: true, force: true });
    },
  };
}
