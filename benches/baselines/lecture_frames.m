% The lecture-10 MATLAB animation (differential drive, a = 0.2 m, d = 0.5 m, wheels 0.5 and
% 0.2 rad/s, dt = 0.1 s for 100 s), run by GNU Octave with the on-screen animation replaced by
% one 800 x 800 PNG per drawn step, for wmr's benchmark.
% Usage: xvfb-run -a octave --no-gui lecture_frames.m OUTDIR [STRIDE]
args = argv();
outdir = args{1};
stride = 5;
if numel(args) > 1
  stride = str2double(args{2});
end
dt = 0.1; t = 0:dt:100;
a = 0.2; d = 0.5;
W = [a/2, a/2; 0, 0; -a/(2*d), a/(2*d)];
omega = [0.5; 0.2];
eta = zeros(3, length(t));
eta(:, 1) = [0.5; 0.5; pi/4];
for i = 1:length(t) - 1
  psi = eta(3, i);
  J = [cos(psi), -sin(psi), 0; sin(psi), cos(psi), 0; 0, 0, 1];
  eta(:, i+1) = eta(:, i) + dt * J * W * omega;
end
l = 0.4; w = 2*d;
body = [-l/2, l/2, l/2, -l/2, -l/2; -w/2, -w/2, w/2, w/2, -w/2];
fig = figure('visible', 'off', 'position', [0 0 800 800]);
n = 0;
for i = 1:stride:length(t)
  psi = eta(3, i);
  R = [cos(psi), -sin(psi); sin(psi), cos(psi)];
  p = R * body;
  fill(p(1, :) + eta(1, i), p(2, :) + eta(2, i), 'g');
  hold on; grid on;
  axis([-1 3 -1 3]); axis square;
  plot(eta(1, 1:i), eta(2, 1:i), 'b-');
  legend('MR', 'Path');
  xlabel('x, [m]'); ylabel('y, [m]');
  print(fig, sprintf('%s/frame_%04d.png', outdir, n), '-dpng', '-r100');
  n = n + 1;
  hold off;
end
