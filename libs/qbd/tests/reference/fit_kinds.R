# Reference values for the mixture and blocked fits of `qbd fit` (R 4.2.2, base R only).
# Run from libs/qbd/cli/tests/data: Rscript ../../../tests/reference/fit_kinds.R
# Output in fit_kinds.out.
options(digits = 12)
# Montgomery, Design and Analysis of Experiments, Example 7.2: the filtration 2^4 of Example
# 6.2 in two blocks, ABCD confounded, block 1 (ABCD = +1) 20 units lower.
d <- read.csv("filtration_two_blocks.csv")
abcd <- d$temperature * d$pressure * d$concentration * d$stir_rate
stopifnot(all((abcd == 1) == (d$block == 1)))
d$A <- d$temperature; d$C <- d$concentration; d$D <- d$stir_rate
d$block <- factor(d$block)
a <- anova(lm(filtration_rate ~ block + A + C + D + A:C + A:D, data = d))
print(a)
m <- lm(filtration_rate ~ A + C + D + A:C + A:D + block, data = d,
        contrasts = list(block = "contr.sum"))
print(summary(m)$coefficients)
ssm <- sum(a[2:6, 2]); sse <- a[7, 2]
h <- hatvalues(m); press <- sum((resid(m) / (1 - h))^2)
cat(sprintf("blocked r2 %.12g adj_r2 %.12g press %.12g pred_r2 %.12g\n", ssm / (ssm + sse),
            1 - (sse / 9) / ((ssm + sse) / 14), press, 1 - press / (ssm + sse)))
cat(sprintf("blocked adeq_precision %.12g\n",
            (max(fitted(m)) - min(fitted(m))) / sqrt(7 * summary(m)$sigma^2 / 16)))
# Prediction for the average block (block column 0) at A = 1, C = -1, D = 1.
b <- coef(m)
row <- c("(Intercept)" = 1, A = 1, C = -1, D = 1, block1 = 0, "A:C" = -1, "A:D" = 1)[names(b)]
se <- sqrt(drop(t(row) %*% vcov(m) %*% row)); tq <- qt(0.975, 9)
cat(sprintf("blocked predict %.12g se %.12g ci %.12g %.12g pi %.12g %.12g\n", sum(row * b), se,
            sum(row * b) - tq * se, sum(row * b) + tq * se,
            sum(row * b) - tq * sqrt(se^2 + summary(m)$sigma^2),
            sum(row * b) + tq * sqrt(se^2 + summary(m)$sigma^2)))
# Cornell, Experiments with Mixtures, sec. 2.7: yarn elongation, Scheffé quadratic.
y <- read.csv("yarn_elongation.csv")
x1 <- y$polyethylene; x2 <- y$polystyrene; x3 <- y$polypropylene; e <- y$elongation
my <- lm(e ~ x1 + x2 + x3 + x1:x2 + x1:x3 + x2:x3 - 1)
print(summary(my)$coefficients)
hy <- hatvalues(my); pr <- sum((resid(my) / (1 - hy))^2); sst <- sum((e - mean(e))^2)
cat(sprintf("yarn press %.12g pred_r2 %.12g adeq_precision %.12g\n", pr, 1 - pr / sst,
            (max(fitted(my)) - min(fitted(my))) / sqrt(6 * summary(my)$sigma^2 / 15)))
cat(sprintf("yarn cooks max %.12g at run %d\n", max(cooks.distance(my)),
            which.max(cooks.distance(my))))
print(predict(my, data.frame(x1 = 0.5, x2 = 0, x3 = 0.5), interval = "confidence", se.fit = TRUE))
print(predict(my, data.frame(x1 = 0.5, x2 = 0, x3 = 0.5), interval = "prediction"))
