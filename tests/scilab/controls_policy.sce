// The controls policy (docs/controls.md) in Xcos: a block reading SINEW_CONTROLS, a partial
// control set with excitations outside [0, 1], simulated for 0.05 s (its warnings go to the
// log, where tests/script_scilab.sh counts them); then the same block with the options
// "controls=strict", whose simulation must fail naming the missing input. Writes the
// outcomes to SINEW_RESULT, then "# complete".
source_dir = getenv("SINEW_SOURCE_DIR");
controls = getenv("SINEW_CONTROLS");
result = getenv("SINEW_RESULT");
loadXcosLibs();
loadScicos();
exec(source_dir + "/sfunction/sinew_block.sci", -1);
sinew_block_link(getenv("SINEW_SCICOS_DIR"));

function message = run_block(options)
    blk = sinew_block("define");
    blk = sinew_block_configure(blk, source_dir + "/models/arm26.osim", controls, options);
    scs_m = scicos_diagram();
    scs_m.props.tf = 0.05;
    scs_m.props.tol = [1e-6, 1e-6, 1e-12, 1.1, 0, 1, 0];
    scs_m.objs(1) = blk;
    message = "ok";
    try
        scicos_simulate(scs_m, list(), "nw");
    catch
        message = strcat(lasterror(), " ");
    end
endfunction

lenient = run_block("outputs=coordinates");
strict = run_block("outputs=coordinates;controls=strict");
fd = mopen(result, "wt");
mfprintf(fd, "lenient: %s\n", lenient);
mfprintf(fd, "strict: %s\n", strict);
mfprintf(fd, "# complete\n");
mclose(fd);
exit(0);
