% The controls policy (docs/controls.md) in Octave: a partial control set gives its missing
% inputs 0 with one warning 'sinew:controls' naming them (evaluations add none), 'strict'
% makes it an error; a .sto table drives the same excitations as the ControlSet; excitations
% outside [0, 1] give one 'sinew:warning' per handle, naming the inputs.
source_dir = getenv('SINEW_SOURCE_DIR');
tmp = getenv('SINEW_TEST_TMP');
arm26 = fullfile(source_dir, 'models', 'arm26.osim');
flexion = fullfile(source_dir, 'models', 'arm26_flexion_controls.xml');

h = sinew_mex('load', arm26);
n = sinew_mex('names', h);

% A partial set: the flexion ControlSet without BRA's control.
text = fileread(flexion);
partial_xml = regexprep(text, '<ControlLinear name="BRA\.excitation">.*?</ControlLinear>', '');
check(isempty(strfind(partial_xml, 'BRA.excitation')), 'the partial set still has BRA');
partial = fullfile(tmp, 'partial_controls.xml');
f = fopen(partial, 'w'); fputs(f, partial_xml); fclose(f);

lastwarn('');
u = sinew_mex_controls(partial, n.inputs);
[msg, id] = lastwarn();
check(strcmp(id, 'sinew:controls'), 'partial set: warning id ''%s''', id);
check(~isempty(strfind(msg, 'no control for input BRA; they get 0')), 'partial set: %s', msg);
printf('partial set: %s\n', msg);
full = sinew_mex_controls(flexion, n.inputs);
lastwarn('');
for t = linspace(0, 1, 11)
  v = u(t);
  w = full(t);
  check(v(6) == 0 && isequal(v(1:5), w(1:5)), 'partial set at t = %g', t);
end
check(isempty(lastwarn()), 'evaluations warned again: %s', lastwarn());

try
  sinew_mex_controls(partial, n.inputs, 'strict');
  check(false, 'strict accepted a partial set');
catch e
  check(strcmp(e.identifier, 'sinew:controls') ...
        && ~isempty(strfind(e.message, 'no control for input BRA')), ...
        'strict: %s %s', e.identifier, e.message);
end

% A .sto table of the same excitations, sampled every 5 ms.
times = linspace(0, 1, 201);
sto = fullfile(tmp, 'flexion_controls.sto');
f = fopen(sto, 'w');
fprintf(f, 'flexion\nversion=1\nnRows=%d\nnColumns=7\ninDegrees=no\nendheader\ntime', numel(times));
fprintf(f, '\t%s.excitation', n.inputs{:});
fprintf(f, '\n');
for t = times
  fprintf(f, '%.17g', t);
  fprintf(f, '\t%.17g', full(t));
  fprintf(f, '\n');
end
fclose(f);
lastwarn('');
table = sinew_mex_controls(sto, n.inputs);
check(isempty(lastwarn()), '.sto: unexpected warning %s', lastwarn());
worst = 0;
for t = times
  worst = max(worst, max(abs(table(t) - full(t))));
end
check(worst <= 1e-15, '.sto and .xml differ by %g at the samples (tolerance 1e-15)', worst);
printf('.sto controls: %d samples, largest difference %g\n', numel(times), worst);

% Out of range: one warning per handle, naming the inputs.
x0 = sinew_mex('initial_states', h);
bad = 0.2 * ones(6, 1);
bad(4) = 1.5;   % BIClong
bad(6) = -0.5;  % BRA
lastwarn('');
[xd, status] = sinew_mex('derivatives', h, 0, x0, bad);
[msg, id] = lastwarn();
check(status == 1 && strcmp(id, 'sinew:warning'), 'clamp: status %d id ''%s''', status, id);
check(~isempty(strfind(msg, 'clamped')) && ~isempty(strfind(msg, ': BIClong, BRA')), ...
      'clamp: %s', msg);
printf('clamp: %s\n', msg);
lastwarn('');
for k = 1:5
  [xd, status] = sinew_mex('derivatives', h, 0.01 * k, x0, bad);
  check(status == 1, 'clamp status at call %d', k);
end
check(isempty(lastwarn()), 'the clamp warned again: %s', lastwarn());
sinew_mex('free', h);
printf('PASS test_controls_policy\n');
