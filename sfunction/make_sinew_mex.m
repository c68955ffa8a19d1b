function make_sinew_mex(sinew_root, varargin)
%MAKE_SINEW_MEX Build sinew_mex (Sinew's C ABI as one MEX function) with MATLAB's mex.
%
%   make_sinew_mex(SINEW_ROOT) compiles sinew_mex.c in the folder of this
%   script against SINEW_ROOT/include and links the Sinew shared library found in
%   SINEW_ROOT/lib (an installed tree) or SINEW_ROOT/build (a build tree). The MEX file is
%   written next to this script; add that folder to the MATLAB path (it also holds
%   sinew_mex_controls.m).
%
%   make_sinew_mex(SINEW_ROOT, 'IncludeDir', DIR, 'LibDir', DIR, 'OutDir', DIR, 'Debug', true)
%   overrides the folders or adds -g.
%
%   On Linux and macOS an rpath to the library folder is added; on Windows put the folder of
%   sinew.dll on PATH before starting MATLAB. In GNU Octave use make_sinew_mex.sh (mkoctfile).
%
%   See docs/octave.md for the commands.

here = fileparts(mfilename('fullpath'));
if nargin < 1 || isempty(sinew_root)
    sinew_root = fullfile(here, '..');
end
p = inputParser;
p.addParameter('IncludeDir', fullfile(sinew_root, 'include'));
p.addParameter('LibDir', '');
p.addParameter('OutDir', here);
p.addParameter('Debug', false);
p.parse(varargin{:});
opts = p.Results;

lib_dir = sinew_find_library(sinew_root, opts.LibDir, opts.IncludeDir, 'make_sinew_mex');

args = {'-R2017b', ...
        ['-I' opts.IncludeDir], ['-I' here], ...
        ['-L' lib_dir], '-lsinew', ...
        '-outdir', opts.OutDir, ...
        fullfile(here, 'sinew_mex.c')};
if opts.Debug
    args = [{'-g'}, args];
end
if isunix
    args = [args, {['LDFLAGS=$LDFLAGS -Wl,-rpath,' lib_dir]}];
end
fprintf('mex %s\n', strjoin(args, ' '));
mex(args{:});
fprintf('Built %s\n', fullfile(opts.OutDir, ['sinew_mex.' mexext]));
end
