// The Flamenco job type (flamenco/manifold_bezier.js), compiled against a stand-in of Flamenco's
// job compiler API that records the tasks and commands: one task per figure or per .blend file,
// each running `blender --command manifold_bezier ...` with the job's settings, and clear errors
// for settings it cannot use. Run with `node --test tests/flamenco/`.

import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";
import vm from "node:vm";

const here = path.dirname(fileURLToPath(import.meta.url));
const script = readFileSync(path.join(here, "..", "..", "flamenco", "manifold_bezier.js"), "utf8");

// Flamenco's `author` and `path` globals, recording what the script builds.
function flamenco() {
    const author = {
        Task(name, type) {
            return { name, type, commands: [], dependencies: [],
                     addCommand(command) { this.commands.push(command); },
                     addDependency(task) { this.dependencies.push(task); } };
        },
        Command(type, parameters) { return { type, parameters }; },
    };
    const context = { author, path: { basename: (p) => path.posix.basename(p) }, print: () => {} };
    vm.createContext(context);
    vm.runInContext(script + "\nthis.JOB_TYPE = JOB_TYPE; this.compileJob = compileJob;", context);
    return context;
}

// Values made in the script's context, as plain values of this one (arrays from another realm
// are never deep-strict-equal to ours).
const plain = (value) => JSON.parse(JSON.stringify(value));

// A job with the job type's defaults, overridden by `settings`.
function compiled(settings) {
    const context = flamenco();
    const defaults = Object.fromEntries(context.JOB_TYPE.settings.map((s) => [s.key, s.default]));
    const job = { settings: { ...defaults, blender_cmd: "/opt/blender/blender", blender_args: "-b -y", ...settings },
                  tasks: [], addTask(task) { this.tasks.push(task); } };
    context.compileJob(job);
    return job.tasks;
}

// The command line a worker runs for a task's one command, as blender-render builds it.
function commandLine(task) {
    assert.equal(task.commands.length, 1);
    const { type, parameters } = task.commands[0];
    assert.equal(type, "blender-render");
    assert.ok(parameters.blendfile.length > 0, "blender-render requires a blend file");
    return [parameters.exe, ...parameters.exeArgs.split(" "), ...parameters.argsBefore, parameters.blendfile,
            ...parameters.args];
}

test("the job type names its settings and their defaults", () => {
    const { JOB_TYPE } = flamenco();
    const keys = JOB_TYPE.settings.map((s) => s.key);
    for (const key of ["action", "figures", "render_output_root", "blendfiles", "save", "engine"]) {
        assert.ok(keys.includes(key), key);
    }
    assert.deepEqual(plain(JOB_TYPE.settings.find((s) => s.key === "action").choices), ["figures", "rebuild"]);
});

test("figures: one task per figure, each rendering only that figure", () => {
    const tasks = compiled({ action: "figures", figures: "7, 1,3-4", render_output_root: "/farm/out",
                             resolution_x: 640, resolution_y: 480, samples: 8, engine: "cycles" });
    assert.deepEqual(tasks.map((t) => t.name), ["figure-1", "figure-3", "figure-4", "figure-7"]);
    for (const task of tasks) {
        assert.equal(task.type, "blender");
        assert.deepEqual(task.dependencies, []);          // figures render independently
    }
    assert.deepEqual(commandLine(tasks[2]), ["/opt/blender/blender", "-b", "-y", "--command", "manifold_bezier", "figures",
                                             "--only", "4", "--out", "/farm/out", "--resolution", "640", "480",
                                             "--samples", "8", "--engine", "cycles"]);
});

test("figures: every figure of the paper by default", () => {
    assert.deepEqual(compiled({ action: "figures" }).map((t) => t.name),
                     [1, 2, 3, 4, 5, 6, 7, 8, 9].map((k) => `figure-${k}`));
});

test("rebuild: one task per .blend file, saving it when asked", () => {
    const tasks = compiled({ action: "rebuild", blendfiles: " /shots/a.blend;/shots/b.blend ;", save: true });
    assert.deepEqual(tasks.map((t) => t.name), ["rebuild-a.blend", "rebuild-b.blend"]);
    assert.deepEqual(commandLine(tasks[1]), ["/opt/blender/blender", "-b", "-y", "--command", "manifold_bezier", "rebuild",
                                             "/shots/b.blend", "--save"]);
    const unsaved = compiled({ action: "rebuild", blendfiles: "/shots/a.blend", save: false });
    assert.deepEqual(plain(unsaved[0].commands[0].parameters.args), []);
});

test("settings it cannot use are errors that say why", () => {
    assert.throws(() => compiled({ action: "rebuild", blendfiles: " ; " }), /no \.blend files given/);
    assert.throws(() => compiled({ action: "figures", figures: "2,x" }), /cannot read 'x'/);
    assert.throws(() => compiled({ action: "figures", figures: "12" }), /has no figure 12/);
    assert.throws(() => compiled({ action: "figures", figures: "5-3" }), /cannot read '5-3'/);
    assert.throws(() => compiled({ action: "render" }), /unknown action 'render'/);
});
