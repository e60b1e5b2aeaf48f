include: ['*']
exclude: [depth_cloud]
flush_period_s: 0.5
batch_messages: 100
