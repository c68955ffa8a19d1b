function ufun = sinew_mex_controls(file, input_names, missing)
% SINEW_MEX_CONTROLS  Excitations of a controls file as a function of time, for sinew_mex.
%   ufun = sinew_mex_controls(file, input_names [, missing])
% file: a ControlSet .xml (ControlLinear, ControlConstant) or a .sto/.mot table, read by
% sinew_mex('read_controls', file). input_names: the model's inputs in order, e.g.
% getfield(sinew_mex('names', h), 'inputs'). ufun(t) returns a column of excitations, one per
% input, evaluated as OpenSim's ControlLinear does: linear interpolation between nodes (steps
% with use_steps), outside the nodes the end line continued (extrapolate) or the end value held.
% A control named BIClong, BIClong.excitation or /forceset/BIClong feeds input BIClong.
% Inputs without a control get `missing` (default 0, [] too) with one warning 'sinew:controls'
% naming them; missing = 'strict' makes that an error 'sinew:controls' (docs/controls.md).
  if nargin < 3 || isempty(missing)
    missing = 0;
  end
  strict = ischar(missing) && strcmp(missing, 'strict');
  if ischar(missing) && ~strict
    error('sinew:usage', ...
          'sinew_mex_controls: missing must be a number or ''strict'', got ''%s''', missing);
  end
  c = sinew_mex('read_controls', file);
  n = numel(input_names);
  curve = zeros(n, 1);
  for i = 1:n
    k = find(strcmp({c.name}, input_names{i}), 1);
    if isempty(k)
      k = find(strcmp({c.target}, input_names{i}), 1);
    end
    if ~isempty(k)
      curve(i) = k;
    end
  end
  absent = input_names(curve == 0);
  missing_value = 0;
  if ~isempty(absent)
    list = strjoin(absent(:)', ', ');
    plural = '';
    if numel(absent) > 1
      plural = 's';
    end
    if strict
      error('sinew:controls', '%s: no control for input%s %s', file, plural, list);
    end
    warning('sinew:controls', ...
            '%s: no control for input%s %s; they get %g (''strict'' makes this an error)', ...
            file, plural, list, missing);
    missing_value = missing;
  end
  % Curves sharing one time grid (the usual case) are interpolated in one call.
  used = curve(curve > 0);
  same_grid = ~isempty(used) && all(arrayfun(@(k) isequal(c(k).t, c(used(1)).t), used)) ...
              && all(arrayfun(@(k) isequal(c(k).use_steps, c(used(1)).use_steps) && ...
                                   isequal(c(k).extrapolate, c(used(1)).extrapolate), used));
  base = zeros(n, 1);
  base(curve == 0) = missing_value;
  if same_grid
    k1 = used(1);
    T = c(k1).t;
    V = zeros(numel(T), numel(used));
    for j = 1:numel(used)
      V(:, j) = c(used(j)).v;
    end
    rows = find(curve > 0);
    ufun = @(t) fill_rows(base, rows, curve_value(T, V, c(k1).use_steps, c(k1).extrapolate, t));
  else
    ufun = @(t) each_curve(c, curve, base, t);
  end
end

function u = fill_rows(u, rows, v)
  u(rows) = v(:);
end

function u = each_curve(c, curve, u, t)
  for i = 1:numel(curve)
    if curve(i) > 0
      k = curve(i);
      u(i) = curve_value(c(k).t, c(k).v, c(k).use_steps, c(k).extrapolate, t);
    end
  end
end

function v = curve_value(T, V, use_steps, extrapolate, t)
  n = numel(T);
  if n == 1
    v = V(1, :);
  elseif t < T(1) || t > T(n)
    if extrapolate && ~use_steps
      if t < T(1)
        a = 1;
      else
        a = n - 1;
      end
      v = V(a, :) + (V(a + 1, :) - V(a, :)) * ((t - T(a)) / (T(a + 1) - T(a)));
    elseif t < T(1)
      v = V(1, :);
    else
      v = V(n, :);
    end
  else
    % first node later than t (as a right bisection)
    hi = find(T > t, 1);
    if isempty(hi)
      v = V(n, :);
      return;
    end
    lo = hi - 1;
    if use_steps
      if t == T(lo)
        v = V(lo, :);
      else
        v = V(hi, :);
      end
    else
      v = V(lo, :) + (V(hi, :) - V(lo, :)) * ((t - T(lo)) / (T(hi) - T(lo)));
    end
  end
end
