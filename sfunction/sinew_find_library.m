function lib_dir = sinew_find_library(sinew_root, lib_dir, include_dir, caller)
%SINEW_FIND_LIBRARY The folder of the Sinew shared library and a check of its header.
%
%   LIB_DIR = sinew_find_library(SINEW_ROOT, LIB_DIR, INCLUDE_DIR, CALLER) returns LIB_DIR
%   if given, else the first of SINEW_ROOT/lib, SINEW_ROOT/build and SINEW_ROOT/lib64 that
%   holds a Sinew library; it fails, naming CALLER (the build script), when there is none or
%   INCLUDE_DIR has no sinew/sinew.h. Used by make_sinew_mex and make_sinew_sfun.

if isempty(lib_dir)
    candidates = {fullfile(sinew_root, 'lib'), fullfile(sinew_root, 'build'), ...
                  fullfile(sinew_root, 'lib64')};
    for k = 1:numel(candidates)
        if ~isempty(dir(fullfile(candidates{k}, '*sinew*')))
            lib_dir = candidates{k};
            break;
        end
    end
end
if isempty(lib_dir)
    error([caller ':nolib'], ...
          'No Sinew library under %s (lib, build, lib64); pass ''LibDir''.', sinew_root);
end
if ~exist(fullfile(include_dir, 'sinew', 'sinew.h'), 'file')
    error([caller ':noheader'], 'No sinew/sinew.h under %s.', include_dir);
end
end
