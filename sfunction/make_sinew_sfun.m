function make_sinew_sfun(sinew_root, varargin)
%MAKE_SINEW_SFUN Build the sinew_sfun S-function (a MEX file) for Simulink.
%
%   make_sinew_sfun(SINEW_ROOT) compiles sinew_sfun.c in the folder of this
%   script against the Sinew headers in SINEW_ROOT/include and links the Sinew shared library
%   found in SINEW_ROOT/lib (an installed tree) or SINEW_ROOT/build (a build tree). The MEX
%   file is written next to this script; add that folder to the MATLAB path.
%
%   make_sinew_sfun(SINEW_ROOT, 'IncludeDir', DIR, 'LibDir', DIR, 'OutDir', DIR) overrides the
%   folders. Extra name-value pairs: 'Debug', true adds -g.
%
%   At run time the operating system must find the Sinew library (libsinew.so on Linux,
%   libsinew.dylib on macOS, sinew.dll on Windows): on Linux the script adds an rpath; on
%   Windows put the DLL's folder on PATH before starting MATLAB.
%
%   Example:
%     make_sinew_sfun('/opt/sinew')
%     addpath(fileparts(which('make_sinew_sfun')))
%
%   See docs/sfunction.md for the block's parameters.

if nargin < 1 || isempty(sinew_root)
    sinew_root = fullfile(fileparts(mfilename('fullpath')), '..');
end
p = inputParser;
p.addParameter('IncludeDir', fullfile(sinew_root, 'include'));
p.addParameter('LibDir', '');
p.addParameter('OutDir', fileparts(mfilename('fullpath')));
p.addParameter('Debug', false);
p.parse(varargin{:});
opts = p.Results;

here = fileparts(mfilename('fullpath'));
lib_dir = sinew_find_library(sinew_root, opts.LibDir, opts.IncludeDir, 'make_sinew_sfun');

args = {'-R2018a', ...
        ['-I' opts.IncludeDir], ['-I' here], ...
        ['-L' lib_dir], '-lsinew', ...
        '-outdir', opts.OutDir, ...
        fullfile(here, 'sinew_sfun.c')};
if opts.Debug
    args = [{'-g'}, args];
end
if isunix && ~ismac
    args = [args, {['LDFLAGS=$LDFLAGS -Wl,-rpath,' lib_dir]}];
elseif ismac
    args = [args, {['LDFLAGS=$LDFLAGS -Wl,-rpath,' lib_dir]}];
end
fprintf('mex %s\n', strjoin(args, ' '));
mex(args{:});
fprintf('Built %s\n', fullfile(opts.OutDir, ['sinew_sfun.' mexext]));
end
