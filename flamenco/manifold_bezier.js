// SPDX-License-Identifier: GPL-3.0-or-later
//
// Flamenco job type for Manifold Bézier: renders the paper's figures, one task per figure, or
// rebuilds the live curves and surfaces of .blend files, one task per file, by running the
// extension's command line (`blender --command manifold_bezier ...`) on the workers. The workers'
// Blender needs the extension installed. Install: copy this file into the `scripts` directory next
// to the flamenco-manager executable and restart the Manager.
//
// Each task runs Flamenco's `blender-render` command, which builds the command line
// {exe} {exeArgs} {argsBefore} {blendfile} {args} and requires a blend file; a figure task has
// none, so the subcommand's name takes that place.

const FIGURES = [1, 2, 3, 4, 5, 6, 7, 8, 9];

const JOB_TYPE = {
    label: "Manifold Bézier",
    description: "Render the figures of 'De Casteljau's algorithm on manifolds', or rebuild the live curves of .blend files",
    settings: [
        {
            key: "action", type: "string", required: true, choices: ["figures", "rebuild"], default: "figures",
            description: "Render figures (one task each) or rebuild .blend files (one task each)",
        },
        {
            key: "figures", type: "string", default: FIGURES.join(","),
            description: "figures: which, as '1,3,7' or '4-6'",
        },
        {
            key: "render_output_root", type: "string", subtype: "dir_path", default: "//figures",
            description: "figures: the directory the PNG and .blend of each figure go to",
        },
        { key: "resolution_x", type: "int32", default: 960, description: "figures: image width in pixels" },
        { key: "resolution_y", type: "int32", default: 640, description: "figures: image height in pixels" },
        { key: "samples", type: "int32", default: 16, description: "figures: render samples" },
        {
            key: "engine", type: "string", choices: ["workbench", "cycles"], default: "workbench",
            description: "figures: render engine",
        },
        {
            key: "blendfiles", type: "string", default: "",
            description: "rebuild: the .blend files, separated by ';'",
        },
        { key: "save", type: "bool", default: true, description: "rebuild: save each file after rebuilding it" },
        { key: "blender_cmd", type: "string", default: "{blender}", visible: "hidden" },
        { key: "blender_args", type: "string", default: "{blenderArgs}", visible: "hidden" },
    ],
};


function compileJob(job) {
    const settings = job.settings;
    if (settings.action === "figures") {
        for (const figure of figureNumbers(settings.figures)) {
            job.addTask(figureTask(settings, figure));
        }
    } else if (settings.action === "rebuild") {
        const files = settings.blendfiles.split(";").map((name) => name.trim()).filter((name) => name.length);
        if (!files.length) {
            throw "rebuild: no .blend files given (setting 'blendfiles', separated by ';')";
        }
        for (const file of files) {
            job.addTask(rebuildTask(settings, file));
        }
    } else {
        throw `unknown action '${settings.action}': expected 'figures' or 'rebuild'`;
    }
}


// The figure numbers of a list like '1,3,7' or '4-6' (each once, in order).
function figureNumbers(text) {
    const chosen = new Set();
    for (const part of String(text).split(",").map((p) => p.trim()).filter((p) => p.length)) {
        const range = part.split("-").map((p) => Number(p.trim()));
        const [low, high] = range.length === 2 ? range : [range[0], range[0]];
        if (range.length > 2 || !Number.isInteger(low) || !Number.isInteger(high) || low > high) {
            throw `figures: cannot read '${part}' (use numbers like '1,3,7' or ranges like '4-6')`;
        }
        for (let figure = low; figure <= high; figure++) {
            if (!FIGURES.includes(figure)) {
                throw `figures: the paper has no figure ${figure} (figures ${FIGURES[0]}-${FIGURES[FIGURES.length - 1]})`;
            }
            chosen.add(figure);
        }
    }
    if (!chosen.size) {
        throw "figures: no figure chosen";
    }
    return [...chosen].sort((a, b) => a - b);
}


function figureTask(settings, figure) {
    const task = author.Task(`figure-${figure}`, "blender");
    task.addCommand(author.Command("blender-render", {
        exe: settings.blender_cmd,
        exeArgs: settings.blender_args,
        argsBefore: ["--command", "manifold_bezier"],
        blendfile: "figures",
        args: ["--only", String(figure), "--out", settings.render_output_root,
               "--resolution", String(settings.resolution_x), String(settings.resolution_y),
               "--samples", String(settings.samples), "--engine", settings.engine],
    }));
    return task;
}


function rebuildTask(settings, file) {
    const task = author.Task(`rebuild-${path.basename(file)}`, "blender");
    task.addCommand(author.Command("blender-render", {
        exe: settings.blender_cmd,
        exeArgs: settings.blender_args,
        argsBefore: ["--command", "manifold_bezier", "rebuild"],
        blendfile: file,
        args: settings.save ? ["--save"] : [],
    }));
    return task;
}
